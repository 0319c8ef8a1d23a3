// The engine's construction and the edits between steps: new grains, the hand-over of the grains.
#include "engine/engine.hpp"

#include <stdexcept>

#include <omp.h>

#include <fmt/format.h>

#include <cmath>
#include <type_traits>

#include "contact/hertz_history.hpp"
#include "contact/hertz_mindlin.hpp"
#include "core/error.hpp"
#include "core/release_storage.hpp"
#include "engine/batch_motion.hpp"
#include "engine/body_lists.hpp"
#include "engine/screen_pairs.hpp"
#include "engine/timestep.hpp"

namespace intrude {

template <class Law>
Engine<Law>::Engine(Particles particles, Domain domain, std::vector<Body> bodies, LawTable<Law> laws,
                    EngineSettings settings)
    : particles_(std::move(particles)),
      domain_(domain),
      bodies_(std::move(bodies)),
      laws_(std::move(laws)),
      settings_(settings) {
  // A body beyond the law table would read another body's law, or past the table's end.
  if (laws_.n_bodies < bodies_.size()) {
    throw std::invalid_argument(fmt::format("the law table covers {} bodies, the engine has {}", laws_.n_bodies, bodies_.size()));
  }
  if (settings_.threads <= 0) settings_.threads = omp_get_max_threads();
  if (settings_.max_impact_speed_m_s > 0.0 && particles_.size() > 0) {
    const double t_c = shortest_contact_time(particles_, laws_, settings_.max_impact_speed_m_s);
    if (settings_.timestep_s > t_c / 10.0) {
      throw InputError("timestep", fmt::format("{:g}", settings_.timestep_s),
                       fmt::format("must be <= t_c/10 = {:g} s (Hertz contact time {:g} s of the smallest grains at "
                                   "{:g} m/s)", t_c / 10.0, t_c, settings_.max_impact_speed_m_s));
    }
  }
  for (double r : particles_.radius) max_radius_ = std::max(max_radius_, r);
  body_loads_.assign(bodies_.size(), BodyLoad{});
}

template <class Law>
void Engine<Law>::add_free_grains(std::span<const GrainInit> grains) {
  complete_kick();
  if (list_state_.built) {
    memory_.remember(particles_, near_entries(), pair_history_, lists_, body_history_);
    list_state_.histories_by_id = true;
  }
  list_state_.built = false;
  list_state_.drift.known = false;
  const Vec3 g = settings_.gravity;
  for (const GrainInit& grain : grains) {
    particles_.add(grain);
    const std::size_t i = particles_.size() - 1;
    GrainLoad& load = particles_.load[i];
    load.fx = particles_.mass[i] * g.x;
    load.fy = particles_.mass[i] * g.y;
    load.fz = particles_.mass[i] * g.z;
  }
}

template <class Law>
Particles Engine<Law>::release_particles() {
  Particles out = std::move(particles_);
  particles_ = Particles{};
  lists_ = NeighborLists{};
  near_ = NearList{};
  spare_near_ = NearList{};
  release_storage(pair_history_);
  release_storage(spare_history_);
  release_storage(near_scratch_);
  release_storage(body_history_);
  memory_ = ContactMemory<History>{};
  release_storage(packed_position_);
  release_storage(owner_in_chunk_);
  release_storage(batches_);
  release_storage(old_body_offsets_);
  release_storage(old_body_index_);
  release_storage(old_body_history_);
  list_state_.built = false;
  step_state_.forces_current = false;
  list_state_.histories_by_id = false;
  return out;
}

template class Engine<HertzHistoryLaw>;
template class Engine<HertzMindlinLaw>;

}  // namespace intrude
