// The grains split over ranks (issue 30, docs/mpi-design.md, stage 1): each rank holds its
// column's grains and, as ghosts, the grains within a cell of it, all in the one-rank run's
// order, so the force loop adds every own grain's contributions in the one-rank order.
//
// At each list build each rank sends each of its grains, with its contacts, to the ranks that
// hold the grain's new cell (its new owner and the ranks that see the cell as a ghost), and
// each rank sorts what it holds as the one-rank run sorts the whole bed: every cell's grains
// are all on each rank that holds the cell, which is all that sort needs. Each step only the
// ghosts travel.
#include "engine/engine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <fmt/format.h>

#include "contact/hertz_history.hpp"
#include "contact/hertz_mindlin.hpp"
#include "core/error.hpp"
#include "engine/decomposition.hpp"
#include "engine/grain_record.hpp"
#include "engine/ordered_gather.hpp"

namespace intrude {

namespace {

struct GhostState {
  GrainMotion motion;
  double x, y, z;
};

// Grains from their records, in the records' order, into `p`'s storage (kept: fresh arrays
// of this size cost more in page faults than the copy itself).
void fill_particles(Particles& p, const std::vector<GrainRecord>& records, GrainId next_id) {
  for (auto* v : {&p.x, &p.y, &p.z, &p.radius, &p.mass, &p.inv_mass, &p.inv_inertia}) v->clear();
  p.motion.clear();
  p.load.clear();
  p.id.clear();
  p.material.clear();
  for (const GrainRecord& g : records) {
    p.x.push_back(g.x);
    p.y.push_back(g.y);
    p.z.push_back(g.z);
    p.motion.push_back(g.motion);
    p.load.push_back(g.load);
    p.radius.push_back(g.radius);
    p.mass.push_back(g.mass);
    p.inv_mass.push_back(g.inv_mass);
    p.inv_inertia.push_back(g.inv_inertia);
    p.id.push_back(g.id);
    p.material.push_back(g.material);
  }
  p.set_next_id(next_id);
}

Particles particles_of(const std::vector<GrainRecord>& records, GrainId next_id) {
  Particles p;
  fill_particles(p, records, next_id);
  return p;
}

}  // namespace

template <class Law>
GrainRecord Engine<Law>::record_of(std::size_t i) const {
  const Particles& p = particles_;
  return {p.motion[i], p.load[i], p.x[i], p.y[i], p.z[i], p.radius[i], p.mass[i], p.inv_mass[i], p.inv_inertia[i],
          decomposition_.split ? decomposition_.key[i] : i, p.id[i], 0, p.material[i]};
}

template <class Law>
template <class PairVisit, class BodyVisit>
void Engine<Law>::own_contacts(std::size_t i, PairVisit&& pair, BodyVisit&& body) const {
  // As saved_contacts() walks them: grain i's near-list entries, then its body-list entries.
  const Particles& p = particles_;
  for (std::uint32_t k = near_.offsets[i]; k < near_.offsets[i + 1]; ++k) {
    const History h = widen_history<History>(pair_history_[k]);
    if (!h.active()) continue;
    const GrainId a = p.id[i], b = p.id[near_.other[k]];
    pair(k - near_.offsets[i], std::min(a, b), std::max(a, b), a < b ? h : h.reversed());
  }
  for (std::uint32_t k = lists_.body_offsets[i]; k < lists_.body_offsets[i + 1]; ++k) {
    if (body_history_[k].active()) body(k - lists_.body_offsets[i], lists_.body_index[k], body_history_[k]);
  }
}

template <class Law>
void Engine<Law>::decompose(Exchange& exchange, std::array<int, 2> x_y_parts, bool balance_load) {
  if (settings_.rest.on()) throw InputError("run.rest_speed", "> 0", "resting grains are not decomposed yet");
  if (x_y_parts[0] != 0 && x_y_parts[0] * x_y_parts[1] != exchange.size()) {
    throw InputError("rank grid", std::to_string(x_y_parts[0]) + " x " + std::to_string(x_y_parts[1]),
                     "must multiply to the rank count, " + std::to_string(exchange.size()));
  }
  decomposition_ = Decomposition{};
  decomposition_.exchange = &exchange;
  decomposition_.parts = x_y_parts;
  decomposition_.balance_load = balance_load;
  list_state_.built = false;
  list_state_.drift.known = false;
  step_state_.forces_current = false;
}

template <class Law>
std::vector<std::pair<std::size_t, std::size_t>> Engine<Law>::own_grain_ranges() const {
  if (decomposition_.split) return decomposition_.own_ranges;
  return {{0, particles_.size()}};
}

template <class Law>
void Engine<Law>::share_own_grains(int team) {
  Decomposition& dec = decomposition_;
  if (dec.thread_team == team) return;
  std::size_t own = 0;
  for (const auto& [b, e] : dec.own_ranges) own += e - b;
  dec.thread_ranges.assign(static_cast<std::size_t>(team), {});
  // Thread t takes own grains [t own / team, (t + 1) own / team) in the ranges' order.
  const auto share_end = [&](std::size_t t) { return (t + 1) * own / static_cast<std::size_t>(team); };
  std::size_t seen = 0, t = 0;
  for (const auto& [b, e] : dec.own_ranges) {
    for (std::size_t i = b; i < e;) {
      while (seen >= share_end(t)) ++t;
      const std::size_t take = std::min(e - i, share_end(t) - seen);
      dec.thread_ranges[t].push_back({i, i + take});
      i += take;
      seen += take;
    }
  }
  dec.thread_team = team;
}

template <class Law>
void Engine<Law>::redistribute() {
  Decomposition& dec = decomposition_;
  Exchange& exchange = *dec.exchange;
  const int me = exchange.rank();
  const int ranks = exchange.size();
  // Restored (restore() put every contact in memory_ on every rank, before the split): the
  // memory serves each rank's grains as it is. Edits after the split are not decomposed yet.
  const bool restored = !dec.split && list_state_.histories_by_id;
  if (dec.split && list_state_.histories_by_id) throw RunError("a decomposed engine takes no edits between steps yet");
  wrap_periodic(particles_, domain_);
  const Particles& p = particles_;
  const std::size_t n = p.size();
  auto own = [&](std::size_t i) { return dec.split ? dec.ghost[i] == 0 : me == 0; };

  // The cut of the grid as it now is: the largest radius is an exact maximum over the ranks.
  double largest_radius = max_radius_;
  for (std::size_t i = 0; i < n; ++i) {
    if (own(i)) largest_radius = std::max(largest_radius, p.radius[i]);
  }
  exchange.max_in_place(std::span<double>(&largest_radius, 1));
  max_radius_ = largest_radius;
  const CellGrid grid(domain_, 2.0 * max_radius_ + settings_.skin_m);
  const Vec3 l = domain_.length();
  ColumnCut cut = dec.parts[0] > 0 ? column_cut(grid, dec.parts[0], dec.parts[1]) : even_column_cut(grid, {l.x, l.y}, ranks);
  if (dec.balance_load) {
    // Each own grain weighs one plus the near-list entries it holds; the sums over the ranks are
    // of whole numbers, so exact in any order, and every rank gets the same cut.
    const std::size_t slabs = static_cast<std::size_t>(grid.n_slabs()), rows = static_cast<std::size_t>(grid.dims()[1]);
    std::vector<double> load(slabs + rows, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      if (!own(i)) continue;
      const std::array<int, 3> c = grid.coords(p.x[i], p.y[i], p.z[i]);
      const double w = 1.0 + (list_state_.built ? static_cast<double>(near_.offsets[i + 1] - near_.offsets[i]) : 0.0);
      load[static_cast<std::size_t>(grid.slab_of_layer(c[0]))] += w;
      load[slabs + static_cast<std::size_t>(c[1])] += w;
    }
    std::vector<double> total(load.size(), 0.0);
    for (const Bytes& b : exchange.all_to_all(std::vector<Bytes>(static_cast<std::size_t>(ranks), bytes_of_records(std::span<const double>(load))))) {
      const std::vector<double> theirs = records_of_bytes<double>(b);
      for (std::size_t k = 0; k < total.size(); ++k) total[k] += theirs[k];
    }
    cut = balanced_column_cut(cut, std::span<const double>(total.data(), slabs), std::span<const double>(total.data() + slabs, rows));
  }
  // The ranks that see each cell as a ghost cell (seers[seer_start[c]] on), and this rank's
  // ghost cells with their owners: kept while the grid and the cut stay as they are.
  auto& halo = dec.halo;
  if (halo.dims != grid.dims() || halo.slab_cuts != cut.slab_cuts || halo.row_cuts != cut.row_cuts) {
    halo = {grid.dims(), cut.slab_cuts, cut.row_cuts, {}, {}, std::vector<int>(grid.n_cells(), -1)};
    std::vector<std::pair<std::uint32_t, int>> seen;
    for (int q = 0; q < ranks; ++q) {
      for (const GhostCell& c : ghost_cells(grid, cut, q)) {
        seen.push_back({c.index, q});
        if (q == me) halo.ghost_owner[c.index] = c.owner;
      }
    }
    std::sort(seen.begin(), seen.end());
    halo.seer_start.assign(grid.n_cells() + 1, 0);
    for (const auto& [c, q] : seen) ++halo.seer_start[c + 1];
    for (std::size_t c = 0; c < grid.n_cells(); ++c) halo.seer_start[c + 1] += halo.seer_start[c];
    for (const auto& [c, q] : seen) halo.seers.push_back(q);
  }
  const std::vector<int>& ghost_owner = halo.ghost_owner;
  auto seers_of = [&](std::uint32_t c) {
    return std::span<const int>(halo.seers.data() + halo.seer_start[c], halo.seer_start[c + 1] - halo.seer_start[c]);
  };

  // Each own grain (before the first build rank 0 speaks for all, each rank holding the same
  // grains) goes, with the contacts whose list entry it holds, to every rank that holds its new
  // cell, as its own or as a ghost, and stays here if this rank is one of them. So each rank
  // ends with every grain of its cells and its ghost cells, which is all the one-rank sort
  // below needs. Only neighbouring columns exchange anything.
  std::vector<std::vector<GrainRecord>> grains_to(static_cast<std::size_t>(ranks));
  std::vector<std::vector<PairRecord<History>>> pairs_to(static_cast<std::size_t>(ranks));
  std::vector<std::vector<BodyRecord<History>>> bodies_to(static_cast<std::size_t>(ranks));
  std::vector<int> targets;
  for (std::size_t i = 0; i < n; ++i) {
    if (!own(i)) continue;
    GrainRecord g = record_of(i);
    const std::array<int, 3> c = grid.coords(g.x, g.y, g.z);
    g.cell = grid.index(c);
    targets.assign(1, cut.rank_of_cell(grid, c));
    const std::span<const int> seers = seers_of(g.cell);
    targets.insert(targets.end(), seers.begin(), seers.end());
    for (int q : targets) {
      const auto to = static_cast<std::size_t>(q);
      grains_to[to].push_back(g);
      if (!list_state_.built) continue;
      own_contacts(i, [&](std::uint32_t, GrainId low, GrainId high, const History& h) { pairs_to[to].push_back({low, high, h}); },
                   [&](std::uint32_t, std::uint16_t body, const History& h) { bodies_to[to].push_back({p.id[i], body, h}); });
    }
  }
  // What each rank sent here, in rank order; this rank's own share stays as it is, unsent.
  auto exchanged = [&](auto& outgoing) {
    using Record = typename std::decay_t<decltype(outgoing)>::value_type::value_type;
    std::vector<Bytes> bytes(static_cast<std::size_t>(ranks));
    for (std::size_t q = 0; q < bytes.size(); ++q) {
      if (q != static_cast<std::size_t>(me)) bytes[q] = bytes_of_records(std::span<const Record>(outgoing[q]));
    }
    const std::vector<Bytes> incoming = exchange.all_to_all(std::move(bytes));
    std::vector<Record> in;
    for (std::size_t q = 0; q < incoming.size(); ++q) {
      if (q == static_cast<std::size_t>(me)) {
        in.insert(in.end(), outgoing[q].begin(), outgoing[q].end());
        continue;
      }
      const std::vector<Record> theirs = records_of_bytes<Record>(incoming[q]);
      in.insert(in.end(), theirs.begin(), theirs.end());
    }
    return in;
  };
  std::vector<GrainRecord> all = exchanged(grains_to);
  const std::vector<PairRecord<History>> all_pairs = exchanged(pairs_to);
  const std::vector<BodyRecord<History>> all_body = exchanged(bodies_to);

  // These grains in the one-rank order: a stable sort by cell of the last build's order, which
  // needs only each cell's own grains, all of them here.
  std::sort(all.begin(), all.end(), [](const GrainRecord& a, const GrainRecord& b) {
    return a.cell != b.cell ? a.cell < b.cell : a.key < b.key;
  });
  for (std::size_t k = 0, in_cell = 0; k < all.size(); ++k) {
    in_cell = k > 0 && all[k].cell == all[k - 1].cell ? in_cell + 1 : 0;
    all[k].key = (static_cast<std::uint64_t>(all[k].cell) << 32) | in_cell;
  }
  const GrainId next_id = particles_.next_id();
  std::vector<GrainRecord> kept;
  dec.key.clear();
  dec.ghost.clear();
  dec.send.assign(static_cast<std::size_t>(ranks), {});
  dec.receive.assign(static_cast<std::size_t>(ranks), {});
  for (const GrainRecord& g : all) {
    const std::array<int, 3> c = grid.coords(g.x, g.y, g.z);
    const int owner = cut.rank_of_cell(grid, c);
    if (owner != me && ghost_owner[g.cell] < 0) continue;
    const auto i = static_cast<std::uint32_t>(kept.size());
    kept.push_back(g);
    dec.key.push_back(g.key);
    dec.ghost.push_back(owner == me ? 0 : 1);
    if (owner != me) {
      dec.receive[static_cast<std::size_t>(owner)].push_back(i);
    } else {
      for (int q : seers_of(g.cell)) dec.send[static_cast<std::size_t>(q)].push_back(i);
    }
  }
  fill_particles(particles_, kept, next_id);
  dec.own_ranges.clear();
  dec.thread_team = 0;
  for (std::size_t i = 0; i < dec.ghost.size(); ++i) {
    if (dec.ghost[i]) continue;
    if (!dec.own_ranges.empty() && dec.own_ranges.back().second == i) {
      ++dec.own_ranges.back().second;
    } else {
      dec.own_ranges.push_back({i, i + 1});
    }
  }

  dec.body_records.assign(static_cast<std::size_t>(grid.n_slabs()), {});
  dec.split = true;
  if (restored) return;  // memory_ holds every contact already, and rebuild_lists takes them from it
  // The contacts of the grains held here, as a restore takes them (each pair was sent once,
  // by the rank owning the grain whose list entry holds it).
  GrainId max_id = 0;
  for (const GrainRecord& g : all) max_id = std::max(max_id, g.id);
  std::vector<std::uint8_t> held(all.empty() ? 0 : static_cast<std::size_t>(max_id) + 1, 0);
  for (GrainId id : particles_.id) held[id] = 1;
  SavedContacts<History> saved;
  for (const auto& c : all_pairs) {
    if (!held[c.low] && !held[c.high]) continue;
    saved.pair_low.push_back(c.low);
    saved.pair_high.push_back(c.high);
    saved.pair_history.push_back(c.history);
  }
  for (const auto& c : all_body) {
    if (!held[c.grain]) continue;
    saved.body_grain.push_back(c.grain);
    saved.body_index.push_back(c.body);
    saved.body_history.push_back(c.history);
  }
  memory_.assign(held.size(), saved);
  list_state_.histories_by_id = true;
  list_state_.built = false;
}

template <class Law>
void Engine<Law>::refresh_ghosts() {
  Decomposition& dec = decomposition_;
  Exchange& exchange = *dec.exchange;
  const Particles& p = particles_;
  std::vector<Bytes> outgoing(static_cast<std::size_t>(exchange.size()));
  for (std::size_t q = 0; q < outgoing.size(); ++q) {
    std::vector<GhostState> states;
    states.reserve(dec.send[q].size());
    for (std::uint32_t i : dec.send[q]) states.push_back({p.motion[i], p.x[i], p.y[i], p.z[i]});
    outgoing[q] = bytes_of_records(std::span<const GhostState>(states));
  }
  const std::vector<Bytes> incoming = exchange.all_to_all(std::move(outgoing));
  Particles& mine = particles_;
  for (std::size_t q = 0; q < incoming.size(); ++q) {
    const std::vector<GhostState> states = records_of_bytes<GhostState>(incoming[q]);
    if (states.size() != dec.receive[q].size()) throw RunError(fmt::format("rank {} sent {} ghosts, {} expected", q, states.size(), dec.receive[q].size()));
    for (std::size_t k = 0; k < states.size(); ++k) {
      const std::uint32_t i = dec.receive[q][k];
      mine.motion[i] = states[k].motion;
      mine.x[i] = states[k].x;
      mine.y[i] = states[k].y;
      mine.z[i] = states[k].z;
      if (packed_position_.size() == mine.size()) packed_position_[i] = {states[k].x, states[k].y, states[k].z, mine.radius[i]};
    }
  }
}

template <class Law>
void Engine<Law>::fold_body_loads_over_ranks() {
  Decomposition& dec = decomposition_;
  Exchange& exchange = *dec.exchange;
  std::vector<BodyLoadRecord> mine;
  for (std::size_t s = 0; s < dec.body_records.size(); ++s) {
    for (BodyLoadRecord r : dec.body_records[s]) {
      r.slab = static_cast<std::uint32_t>(s);
      mine.push_back(r);
    }
  }
  // The cells, and so the keys, are numbered slab by slab: key order is slab order.
  const std::vector<BodyLoadRecord> all =
      gather_in_key_order(exchange, 0, std::span<const BodyLoadRecord>(mine), [](const BodyLoadRecord& r) { return std::pair(r.key, r.entry); });
  std::vector<BodyLoad> total(bodies_.size());
  if (exchange.rank() == 0) {
    // finish_forces's sums, slab by slab, each slab's from zero in the one-rank order.
    std::size_t k = 0;
    std::vector<BodyLoad> slab(bodies_.size());
    for (int s = 0; s < lists_.n_slabs; ++s) {
      for (BodyLoad& l : slab) l = BodyLoad{};
      for (; k < all.size() && all[k].slab == static_cast<std::uint32_t>(s); ++k) {
        BodyLoad& load = slab[all[k].body];
        load.force -= all[k].force_on_grain;
        load.torque -= all[k].lever;
        ++load.contacts;
      }
      for (std::size_t b = 0; b < bodies_.size(); ++b) {
        total[b].force += slab[b].force;
        total[b].torque += slab[b].torque;
        total[b].contacts += slab[b].contacts;
      }
    }
    if (k != all.size()) throw RunError("fold_body_loads_over_ranks: a record's slab is out of order");
  }
  Bytes bytes = bytes_of_records(std::span<const BodyLoad>(total));
  exchange.broadcast(0, bytes);
  body_loads_ = records_of_bytes<BodyLoad>(bytes);
  if (recorded_body_ >= 0) gather_recorded_contacts();
}

namespace {

struct KeyedContact {
  std::uint64_t key;
  std::uint32_t entry;
  BodyContactRecord contact;
};

}  // namespace

template <class Law>
void Engine<Law>::gather_recorded_contacts() {
  // A slab's recorded contacts are its own grains' contacts with the recorded body, in the
  // order of its load records: pair them with those records' keys.
  Decomposition& dec = decomposition_;
  std::vector<KeyedContact> mine;
  for (std::size_t s = 0; s < dec.body_records.size(); ++s) {
    std::size_t next = 0;
    for (const BodyLoadRecord& r : dec.body_records[s]) {
      if (r.body != recorded_body_) continue;
      mine.push_back({r.key, r.entry, slab_contacts_[s].at(next++)});
    }
    if (next != slab_contacts_[s].size()) throw RunError("gather_recorded_contacts: a slab's contacts do not match its records");
  }
  const std::vector<KeyedContact> all = gather_in_key_order(*dec.exchange, 0, std::span<const KeyedContact>(mine),
                                                            [](const KeyedContact& c) { return std::pair(c.key, c.entry); });
  std::vector<BodyContactRecord> merged;
  merged.reserve(all.size());
  for (const KeyedContact& c : all) merged.push_back(c.contact);
  Bytes bytes = bytes_of_records(std::span<const BodyContactRecord>(merged));
  dec.exchange->broadcast(0, bytes);
  body_contacts_ = records_of_bytes<BodyContactRecord>(bytes);
}

namespace {

template <class History>
struct OrderedPair {
  std::uint64_t key;  // the list owner's
  std::uint32_t entry;
  PairRecord<History> contact;
};

template <class History>
struct OrderedBody {
  std::uint64_t key;
  std::uint32_t entry;
  BodyRecord<History> contact;
};

}  // namespace

template <class Law>
typename Engine<Law>::WholeBed Engine<Law>::whole_bed(int root) const {
  const Decomposition& dec = decomposition_;
  if (!dec.split) return {particles_, saved_contacts()};
  Exchange& exchange = *dec.exchange;
  std::vector<GrainRecord> grains;
  std::vector<OrderedPair<History>> pairs;
  std::vector<OrderedBody<History>> body_contacts;
  for (const auto& [begin, end] : dec.own_ranges) {
    for (std::size_t i = begin; i < end; ++i) {
      grains.push_back(record_of(i));
      if (!list_state_.built) continue;
      own_contacts(i, [&](std::uint32_t entry, GrainId low, GrainId high, const History& h) { pairs.push_back({dec.key[i], entry, {low, high, h}}); },
                   [&](std::uint32_t entry, std::uint16_t body, const History& h) {
                     body_contacts.push_back({dec.key[i], entry, {particles_.id[i], body, h}});
                   });
    }
  }
  const auto by_key = [](const auto& r) { return std::pair(r.key, r.entry); };
  const std::vector<GrainRecord> all = gather_in_key_order(exchange, root, std::span<const GrainRecord>(grains), [](const GrainRecord& g) { return g.key; });
  const auto all_pairs = gather_in_key_order(exchange, root, std::span<const OrderedPair<History>>(pairs), by_key);
  const auto all_body = gather_in_key_order(exchange, root, std::span<const OrderedBody<History>>(body_contacts), by_key);
  WholeBed bed;
  if (exchange.rank() != root) return bed;
  bed.particles = particles_of(all, particles_.next_id());
  for (const auto& r : all_pairs) {
    bed.contacts.pair_low.push_back(r.contact.low);
    bed.contacts.pair_high.push_back(r.contact.high);
    bed.contacts.pair_history.push_back(r.contact.history);
  }
  for (const auto& r : all_body) {
    bed.contacts.body_grain.push_back(r.contact.grain);
    bed.contacts.body_index.push_back(r.contact.body);
    bed.contacts.body_history.push_back(r.contact.history);
  }
  return bed;
}

template <class Law>
Particles Engine<Law>::whole_grains_everywhere() const {
  const Decomposition& dec = decomposition_;
  Exchange& exchange = *dec.exchange;
  std::vector<GrainRecord> grains;
  for (const auto& [begin, end] : dec.own_ranges) {
    for (std::size_t i = begin; i < end; ++i) grains.push_back(record_of(i));
  }
  const std::vector<GrainRecord> merged = gather_in_key_order(exchange, 0, std::span<const GrainRecord>(grains), [](const GrainRecord& g) { return g.key; });
  Bytes bytes = bytes_of_records(std::span<const GrainRecord>(merged));
  exchange.broadcast(0, bytes);
  return particles_of(records_of_bytes<GrainRecord>(bytes), particles_.next_id());
}

template <class Law>
void Engine<Law>::inject_nan_velocity(GrainId id) {
  if (!decomposition_.split) {
    Particles& p = mutable_particles();
    const std::size_t i = p.index_of(id);
    if (i < p.size()) p.motion[i].vx = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  const std::size_t i = particles_.index_of(id);
  for (const auto& [begin, end] : decomposition_.own_ranges) {
    if (i >= begin && i < end) particles_.motion[i].vx = std::numeric_limits<double>::quiet_NaN();
  }
  // As after the edit of one rank's grains: the forces computed again before the next step,
  // from every ghost as its owner now holds it.
  refresh_ghosts();
  step_state_.forces_current = false;
}

#define INTRUDE_ENGINE_MEMBERS(L) \
  template void Engine<L>::inject_nan_velocity(GrainId id); \
  template void Engine<L>::gather_recorded_contacts(); \
  template Particles Engine<L>::whole_grains_everywhere() const; \
  template typename Engine<L>::WholeBed Engine<L>::whole_bed(int root) const; \
  template GrainRecord Engine<L>::record_of(std::size_t i) const; \
  template void Engine<L>::fold_body_loads_over_ranks(); \
  template void Engine<L>::decompose(Exchange& exchange, std::array<int, 2> x_y_parts, bool balance_load); \
  template std::vector<std::pair<std::size_t, std::size_t>> Engine<L>::own_grain_ranges() const; \
  template void Engine<L>::redistribute(); \
  template void Engine<L>::share_own_grains(int team); \
  template void Engine<L>::refresh_ghosts();
INTRUDE_ENGINE_MEMBERS(HertzHistoryLaw)
INTRUDE_ENGINE_MEMBERS(HertzMindlinLaw)
#undef INTRUDE_ENGINE_MEMBERS

}  // namespace intrude
