// The rain preparation (protocol/rain.hpp): its insertion places grains without overlaps, among
// themselves and against grains already there (periodic images included), at the volume flux
// asked for; a short rain in an engine holds the scheduled number of grains; and a rained bed
// ends below the settle criterion.
#include <gtest/gtest.h>

#include <cmath>

#include "contact/hertz_history.hpp"
#include "core/rng.hpp"
#include "io/scenario.hpp"
#include "protocol/pour.hpp"
#include "protocol/rain.hpp"

namespace intrude {
namespace {

Scenario rain_scenario(double flux = 0.05, double bed_height = 0.015) {
  toml::table t = toml::parse(R"(
seed = 11
threads = 1
[container]
length_x = 0.02
length_y = 0.02
height = 0.15
[preparation]
bed_height = 0.015
[intruder]
diameter = 0.006
max_depth = 0.003
speeds = [0.5]
)");
  Scenario s = parse_scenario(t);
  s.preparation.rain_flux_m_s = flux;
  s.preparation.bed_height_m = bed_height;
  return s;
}

double volume(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }

// Every pair of `a` against `b` (a == b: each pair once), by the minimum image.
int overlaps(const Domain& d, const std::vector<GrainInit>& a, const std::vector<GrainInit>& b, bool same) {
  int n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = same ? i + 1 : 0; j < b.size(); ++j) {
      const double reach = a[i].radius + b[j].radius;
      if (norm2(d.displacement(a[i].position, b[j].position)) < reach * reach * (1.0 - 1e-12)) ++n;
    }
  }
  return n;
}

TEST(Rain, BatchesNeverOverlapEachOtherOrTheGrainsAlreadyThere) {
  const Scenario s = rain_scenario(0.05, 0.05);
  const Container c = make_container(s);
  Particles existing;
  std::vector<GrainInit> all;
  for (std::uint64_t k = 0; k < 4; ++k) {
    const std::vector<GrainInit> batch = rain_batch(s, c, k, existing);
    ASSERT_FALSE(batch.empty());
    EXPECT_EQ(overlaps(c.domain, batch, batch, true), 0) << "batch " << k;
    EXPECT_EQ(overlaps(c.domain, batch, all, false), 0) << "batch " << k;
    // Inside the box, at rest or at the rain's speed, of the grains' sizes.
    for (const GrainInit& g : batch) {
      EXPECT_GE(g.position.x, c.domain.lo.x);
      EXPECT_LT(g.position.x, c.domain.hi.x);
      EXPECT_LT(g.position.z + g.radius, s.container.height_m);
      EXPECT_GE(g.radius, 0.5 * s.grains.diameter_m * (1.0 - 0.5 * s.grains.polydispersity));
      EXPECT_LE(g.radius, 0.5 * s.grains.diameter_m * (1.0 + 0.5 * s.grains.polydispersity));
      EXPECT_EQ(g.velocity.z, -s.preparation.rain_speed_m_s);
    }
    // By the next batch this one has fallen at least the layer's thickness (its top grains
    // exactly that, from rest): the least it can have left the layer.
    for (GrainInit g : batch) {
      g.position.z -= rain_geometry(s).layer_m;
      existing.add(g);
      all.push_back(g);
    }
  }
}

TEST(Rain, GrainsInTheLayerAreAvoided) {
  const Scenario s = rain_scenario(0.05, 0.05);
  const Container c = make_container(s);
  // Grains bounced up into batch 3's layer, on both sides of a periodic edge.
  const std::vector<GrainInit> probe = rain_batch(s, c, 3, Particles{});
  Particles splash;
  Rng rng(5);
  for (int k = 0; k < 60; ++k) {
    const GrainInit& at = probe[static_cast<std::size_t>(k) % probe.size()];
    const double x = k % 2 == 0 ? c.domain.hi.x - 1e-4 : at.position.x;
    splash.add({{x, at.position.y, at.position.z + 1e-4 * rng.uniform()}, {}, {}, 0.0011, 3000.0, 0});
  }
  std::vector<GrainInit> splashed;
  for (std::size_t i = 0; i < splash.size(); ++i) splashed.push_back({splash.position(i), {}, {}, splash.radius[i], 3000.0, 0});
  const std::vector<GrainInit> batch = rain_batch(s, c, 3, splash);
  EXPECT_EQ(overlaps(c.domain, batch, splashed, false), 0);
  EXPECT_EQ(batch.size(), probe.size());
}

TEST(Rain, FluxIsTheOneAskedFor) {
  for (double flux : {0.02, 0.05, 0.1}) {
    SCOPED_TRACE(flux);
    const Scenario s = rain_scenario(flux, 0.05);
    const Container c = make_container(s);
    const RainGeometry g = rain_geometry(s);
    const double area = cross_section_m2(s.container);
    const std::uint64_t n_batches = rain_batch_count(s);
    double inserted = 0.0;
    Particles none;
    for (std::uint64_t k = 0; k + 1 < n_batches; ++k) {
      for (const GrainInit& grain : rain_batch(s, c, k, none)) inserted += volume(grain.radius);
      // Solid volume per area per time, over the batches so far: the flux, within the draw of
      // the sizes (a few hundred grains) and one grain's rounding per batch.
      const double measured = inserted / (area * g.period_s * static_cast<double>(k + 1));
      EXPECT_NEAR(measured, flux, 0.1 * flux) << "after batch " << k;
    }
    // A layer is filled to at most the insertion packing (the batch's solid volume over the
    // layer's): below it when the rain's speed clears the layer within the shortest period.
    EXPECT_LE(flux * g.period_s / g.layer_m, kRainLayerPacking * 1.001);
    // Falling from rest, exactly to it (within the rounding of the period to whole milliseconds).
    Scenario from_rest = s;
    from_rest.preparation.rain_speed_m_s = 0.0;
    const RainGeometry g0 = rain_geometry(from_rest);
    if (g0.period_s > 2.0 * kRainMinPeriod_s) {
      EXPECT_NEAR(flux * g0.period_s / g0.layer_m, kRainLayerPacking, 0.05 * kRainLayerPacking);
    }
    // The whole bed, no more: guess_packing x area x bed_height of grains.
    EXPECT_EQ(rain_count_through(s, n_batches - 1), bed_grain_count(s));
    EXPECT_LT(rain_count_through(s, n_batches - 2), bed_grain_count(s));
  }
}

TEST(Rain, AnEngineHoldsTheScheduledGrainsAndEndsStill) {
  Scenario s = rain_scenario(0.05);
  s.preparation.stiffness_factor = 0.01;
  const Container c = make_container(s);
  auto [engine, state] = start_rain<HertzHistoryLaw>(s, c, c.walls);
  EXPECT_EQ(engine.particles().size(), rain_count_through(s, 0));
  std::size_t n_at_end = 0;
  std::vector<std::pair<double, std::size_t>> seen;
  const SettledBed<HertzHistoryLaw> bed =
      rain_and_settle(std::move(engine), state, s, c, [&](const SettleProgress& p) { seen.emplace_back(p.time_s, p.n_grains); }, {});
  n_at_end = bed.engine.particles().size();
  EXPECT_EQ(n_at_end, bed_grain_count(s));
  // A batch is inserted at the first chunk boundary past each period: the count at the end of a
  // chunk is that of the batches due by its start.
  const double period = rain_geometry(s).period_s;
  for (std::size_t k = 1; k < seen.size(); ++k) {
    const double start = seen[k - 1].first;
    const auto due = static_cast<std::uint64_t>(std::floor(start / period + 0.5 + 1e-9));
    if (due >= rain_batch_count(s)) break;
    const std::size_t expected = rain_count_through(s, due);
    EXPECT_LE(seen[k].second, expected + rain_count_through(s, 0)) << "chunk ending at " << seen[k].first;
    EXPECT_GE(seen[k].second + rain_count_through(s, 0), expected) << "chunk ending at " << seen[k].first;
  }
  EXPECT_LT(bed.rms_speed_m_s, settled_speed_m_s(s));
  EXPECT_GT(bed.profile.phi_bulk, 0.55);
  ASSERT_FALSE(bed.log.empty());
  EXPECT_EQ(bed.log.back().stiffness_factor, 1.0);
}

// preparation.rain_skin is the skin while the contacts are softened, and only then.
TEST(Rain, TheRainSkinHoldsWhileTheContactsAreSoft) {
  Scenario s = rain_scenario(0.05);
  s.preparation.rain_skin_m = 1.2e-3;
  const Container c = make_container(s);
  auto soft = start_rain<HertzHistoryLaw>(s, c, c.walls);
  EXPECT_EQ(soft.first.settings().skin_m, 1.2e-3);
  s.preparation.stiffness_factor = 1.0;
  auto real = start_rain<HertzHistoryLaw>(s, c, c.walls);
  EXPECT_EQ(real.first.settings().skin_m, s.run.skin_m);
}

}  // namespace
}  // namespace intrude
