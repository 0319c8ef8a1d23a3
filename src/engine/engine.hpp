#pragma once
// The time-step loop: velocity Verlet with rotation (the LAMMPS nve/sphere scheme), gravity,
// grain-grain and grain-body contacts through one contact law, Verlet lists with a skin, and
// the load on every body summed each step for probes.
//
// Step: half kick (v, w) -> drift (x) -> move bodies -> rebuild lists if stale -> forces ->
// half kick. Within run() the last half kick is carried into the next step's first, in the
// same pass (see StateView); between public calls every step is complete. The force loop parallelises over slabs (see neighbor/neighbor_lists.hpp); the
// trajectory does not depend on the thread count.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "contact/hertz_history.hpp"
#include "contact/hertz_mindlin.hpp"
#include "contact/kinematics.hpp"
#include "contact/law_table.hpp"
#include "contact/pair_batch.hpp"
#include "core/particles.hpp"
#include "engine/contact_batch.hpp"
#include "engine/contact_partner.hpp"
#include "engine/exchange.hpp"
#include "engine/grain_record.hpp"
#include "engine/probe.hpp"
#include "engine/rest_zones.hpp"
#include "engine/slab_claims.hpp"
#include "geometry/body.hpp"
#include "geometry/body_path.hpp"
#include "core/domain.hpp"
#include "neighbor/contact_memory.hpp"
#include "neighbor/near_list.hpp"
#include "neighbor/neighbor_lists.hpp"

namespace intrude {

struct EngineSettings {
  double timestep_s = 1e-6;
  Vec3 gravity{0.0, 0.0, -9.81};  // m/s^2
  double skin_m = 4e-4;
  // The near list's gap as a fraction of the skin. In-process A/B on the 104k bed against the
  // Verlet list alone: see docs/performance.md. Grains raining onto a bed cross a small gap in
  // a few steps, so a preparation takes a wider one.
  double near_gap_per_skin = 0.125;
  int threads = 1;              // 0 = all cores
  // The largest relative speed a contact is expected to see; with it the engine refuses a
  // time step above t_c/10 (InputError on "timestep"). 0 skips the check.
  double max_impact_speed_m_s = 0.0;

  // Instability guards, checked every step (see docs/checkpoints.md). A grain-grain overlap
  // above max_overlap_fraction of the pair's mean diameter, or a grain-body overlap above that
  // fraction of the grain's diameter, stops the run; 0 turns the check off.
  double max_overlap_fraction = 0.0;
  // Grain centres must stay within [lo, hi] along each bounded axis and, if radius > 0,
  // within `radius` of the vertical line through axis_xy. Unbounded axes (periodic) are free.
  struct Containment {
    bool bounded[3] = {false, false, false};
    Vec3 lo, hi;
    double radius = 0.0;
    double axis_x = 0.0, axis_y = 0.0;
  } containment;
  // Appended to every instability message (what to change, in the caller's terms).
  std::string instability_hint;
  // Resting grains (engine/rest_zones.hpp): off by default.
  RestSettings rest;
};

// One active contact as seen by observers (after the last force evaluation).
template <class Law>
struct ContactRecord {
  std::uint32_t i;
  ContactPartner other;
  ContactKinematics kinematics;
  typename Law::History history;  // a copy: the engine may store it in another precision
};

template <class Law>
class Engine {
 public:
  using History = typename Law::History;

  Engine(Particles particles, Domain domain, std::vector<Body> bodies, LawTable<Law> laws,
         EngineSettings settings);

  void step();
  // Runs n steps, calling each probe after every `every`-th step.
  void run(std::uint64_t n_steps, std::span<const ProbeSchedule> probes = {});

  const Particles& particles() const { return particles_; }
  // Mutable access for set-up or edits between steps: the lists are rebuilt and the forces
  // recomputed before the next step, and contact histories are kept (under grain ids).
  // A fault on purpose (run.inject_nan_at_step): grain `id`'s x velocity made NaN between steps,
  // as an edit through mutable_particles(); decomposed (a collective), on the rank that owns
  // the grain, its ghosts refreshed, the forces computed again, the lists not rebuilt.
  void inject_nan_velocity(GrainId id);
  Particles& mutable_particles() {
    list_state_.drift.known = false;
    if (list_state_.built) {
      memory_.remember(particles_, near_entries(), pair_history_, lists_, body_history_);
      list_state_.histories_by_id = true;
    }
    list_state_.built = false;
    step_state_.forces_current = false;
    return particles_;
  }
  // Appends grains that touch nothing yet (the caller keeps them clear of every grain and
  // body, as a rain's insertion does). Their force is their weight, so the other grains' forces
  // stay those of the last evaluation and no spring advances twice; the lists are rebuilt
  // before the next step, histories kept.
  void add_free_grains(std::span<const GrainInit> grains);
  // Multiplies every grain's velocity and spin by `factor` (a preparation's quench), keeping
  // the lists and the forces of the last evaluation.
  void scale_velocities(double factor);
  // Hands the grains over and frees every other per-grain array: for a caller that keeps the
  // grains and drops the engine, without a copy. The engine cannot step afterwards.
  Particles release_particles();
  std::span<const Body> bodies() const { return bodies_; }
  // Bodies may be moved or re-driven, not added: the law table and loads are sized for them.
  std::span<Body> mutable_bodies() { return bodies_; }
  std::span<const BodyLoad> body_loads() const { return body_loads_; }
  // Moves body `b` along `path` from time start_time_s on: after each step its reference
  // point is at start_origin + path.displacement(t - start_time_s) and its velocity and angular
  // velocity are the path's there; a plate's axes turn by the angular velocity at mid-step.
  // The drive is not part of a checkpoint: after a restore the caller sets it again, with the
  // same start, and the body continues as if never stopped.
  void drive_body(std::size_t b, BodyPath path, double start_time_s, const Vec3& start_origin);
  // Keeps every grain contact of body `b` at each force evaluation (BodyContactRecord, handed
  // to the probes in StateView::body_contacts), for a stress map of its surface; -1: none.
  // The forces do not depend on it.
  void record_contacts_of(int b) { recorded_body_ = b; }
  std::span<const BodyContactRecord> recorded_contacts() const { return body_contacts_; }
  const Domain& domain() const { return domain_; }
  const LawTable<Law>& laws() const { return laws_; }
  const EngineSettings& settings() const { return settings_; }
  // Turns resting grains on, off or to other settings between steps (a preparation rests the
  // bed only while grains rain onto it). Taking effect at once, it classifies the grains as a
  // list build would, so a run that changes it at a chunk boundary continues as one restored
  // there with the new settings.
  void set_rest(const RestSettings& rest);
  // The trajectory does not depend on it, so a copy may run on fewer threads.
  void set_threads(int threads) { settings_.threads = threads > 0 ? threads : 1; }
  double time() const { return time_; }
  std::uint64_t step_count() const { return step_; }
  std::uint64_t rebuild_count() const { return rebuilds_; }
  std::uint64_t body_rebuild_count() const { return body_rebuilds_; }
  std::uint64_t near_rebuild_count() const { return near_rebuilds_; }
  // With rest on: the grains resting since the last classification, and the sum over steps of
  // the resting grains (the work saved, in grain-steps).
  std::size_t resting_grains() const { return resting_count_; }
  std::uint64_t resting_grain_steps() const { return resting_grain_steps_; }
  StateView view() const {
    StateView v{particles_, bodies_, body_loads_, time_, step_};
    v.body_contacts = body_contacts_;
    return v;
  }

  // Visits every touching contact of the current configuration (positions and velocities as
  // they are now) with its stored history.
  template <class Visitor>
  void for_each_contact(Visitor&& visit) const;

  // Computes forces for the current state without advancing (called once at start-up).
  void compute_forces();

  // The active contacts by grain ids (for a checkpoint), and their restoration into an engine
  // built from the saved grains; the step counter goes with them.
  //
  // Exact continuation. A checkpoint is taken between steps, where the grains' forces belong
  // to their current positions and the histories have already been advanced by that force
  // evaluation. restore() therefore keeps the saved forces (Particles::fx..tz) instead of
  // evaluating them again (a second evaluation would advance every tangential spring twice),
  // and rebuilds the neighbour lists at once, which re-sorts the grains and so changes the
  // order of the force sums. To make that re-sort harmless, the protocol loops call
  // renew_lists() at every checkpoint boundary whether or not they write a checkpoint there,
  // and write the checkpoint just before: an uninterrupted run and one restored from any
  // boundary then rebuild from the same grains in the same order and continue bit for bit.
  SavedContacts<History> saved_contacts() const;
  void restore(const SavedContacts<History>& contacts, std::uint64_t step);
  // Rebuilds the neighbour lists now (histories kept): what restore() does to a fresh engine.
  void renew_lists() { rebuild_lists(); }

  // Splits the grains over the exchange's ranks (issue 30, docs/mpi-design.md): from the next
  // list build on, this engine holds the grains of its rank's column and, as ghosts, the other
  // ranks' grains within a cell of it, and every rank's own grains move as those of a
  // one-rank run would, to the bit; so do free bodies, whose loads are folded over the ranks.
  // Called once on every rank, each engine built from the same grains and settings, before the
  // first step or the restore. particles(), view() and for_each_contact() then see this rank's
  // grains (own and ghosts); whole_bed() and the probes inside run() see the whole bed. Not yet:
  // resting grains and edits between steps (docs/mpi-design.md).
  // `x_y_parts`: the columns along x and y (their product the rank count); {0, 0} picks the
  // split with the least halo. `balance_load`: at every list build the cuts move so that each
  // column holds as nearly equal a share of the grains and their contacts as whole slabs and
  // rows allow. Any split gives the same bytes.
  void decompose(Exchange& exchange, std::array<int, 2> x_y_parts = {0, 0}, bool balance_load = false);
  // The local index ranges of this rank's own grains (all grains when not decomposed).
  std::vector<std::pair<std::size_t, std::size_t>> own_grain_ranges() const;
  // The whole bed as the one-rank engine would hold it here, at `root` (the other ranks get
  // nothing): the grains in its order and its saved_contacts(), for a checkpoint that any rank
  // count restores (each rank builds an engine from them, decomposes it and restores). Called
  // on every rank, between steps. Not decomposed: the grains and saved_contacts() as they are.
  struct WholeBed {
    Particles particles;
    SavedContacts<History> contacts;
  };
  WholeBed whole_bed(int root) const;
  // The grains as the one-rank engine holds them, on every rank: this engine's own, or,
  // decomposed, the whole bed gathered into `scratch` (a collective, between steps). For the
  // decisions a protocol takes from all the grains, such as where an intruder starts.
  const Particles& whole_grains(Particles& scratch) const {
    if (!decomposition_.split) return particles_;
    scratch = whole_grains_everywhere();
    return scratch;
  }

 private:
  void rebuild_lists();
  void rebuild_body_lists_only();
  // Decomposed (decompose): at each list build, each own grain and its contacts to the ranks
  // that hold its new cell, and what this rank then holds put in the one-rank order; each step,
  // the ghosts' positions and motion from their owners.
  void redistribute();
  void refresh_ghosts();
  GrainRecord record_of(std::size_t i) const;  // key: the one-rank order (decomposed), else the index
  // Grain i's active contacts as saved_contacts() walks them: pair(entry, low id, high id, the
  // history seen from the low id) over its near-list entries, then body(entry, body, history).
  template <class PairVisit, class BodyVisit>
  void own_contacts(std::size_t i, PairVisit&& pair, BodyVisit&& body) const;
  // Decomposed: the own grains shared among the threads of a team for the kicks and the drift
  // (again after each redistribution); called before the team starts.
  void share_own_grains(int team);
  // f(begin, end) over the grain ranges thread `thread` of a team kicks and drifts: its slabs'
  // grains, or, decomposed, its share of the own grains (share_own_grains).
  template <class F>
  void for_grains_of_thread(int thread, int team, F&& f) const;
  // The near list (neighbor/near_list.hpp) rebuilt from the Verlet list, histories carried over,
  // and the force loop's index of it (owner_in_chunk_, batch_contacts_).
  void rebuild_near_list();
  // After a re-sort (order as rebuild_neighbor_lists returns it), the springs of the new near and
  // body lists from the old ones.
  void carry_histories(std::span<const std::uint32_t> order);
  void index_near_list();
  // With rest on, after each list build: which grains rest, and which owners of the near list
  // hold only pairs of resting grains (still_owner_), which the force loop skips.
  enum class ListBuild { all, near, bodies_only };
  void classify_rest(ListBuild after);
  void mark_touching();  // touching_: each grain touches a grain or a body (for classify_rest)
  PairEntries near_entries() const { return {near_.offsets, near_.other}; }
  double near_gap_m() const { return settings_.near_gap_per_skin * settings_.skin_m; }
  // A step that leaves its second half kick pending (step_state_.kick_pending), and the kick applied.
  void advance();
  void complete_kick();
  void kick_free_bodies(double half_dt);  // the bodies that the grains move (BodyDynamics)
  // The grains run() hands its probes: the step's pending kick applied on the first read.
  class RunGrains final : public PendingGrains {
   public:
    explicit RunGrains(Engine& engine) : engine_(engine) {}
    // Decomposed: every rank's probes see the whole bed, the one-rank run's grains in its order
    // (a collective: the probes read the grains on the same steps on every rank, as they decide
    // from the replicated bodies and these grains).
    const Particles& complete() override {
      engine_.complete_kick();
      if (!engine_.decomposition_.split) return engine_.particles_;
      whole_ = engine_.whole_grains_everywhere();
      return whole_;
    }

   private:
    Engine& engine_;
    Particles whole_;
  };
  Particles whole_grains_everywhere() const;
  bool use_threads() const;
  int team_size() const;  // threads in the parallel regions (1 without threads)
  // The slabs [first, last) of a thread of a team, and their grains: what it kicks, drifts and
  // zeroes the forces of (the force loop shares slabs by colour, share_slabs). Needs built lists.
  std::pair<int, int> thread_slabs(int thread, int team) const;
  std::pair<std::size_t, std::size_t> thread_grains(int thread, int team) const;
  void prepare_forces();  // renews stale lists (serially) and sizes the per-thread scratch
  void forces_of_thread(int thread, int team);
  void share_slabs(int team);  // which slabs of each colour each thread computes
  void reset_forces(std::size_t begin, std::size_t end);  // grains [begin, end) to their weights
  void finish_forces();   // sums the body loads and checks the overlap guard
  // Forces in one parallel region.
  void evaluate_forces();
  // A half kick of grains [begin, end). `twice`: the pending half kick of the last step first,
  // in the same pass. `check`: false if a kicked velocity is not finite (one reduction).
  // drift returns the largest squared displacement since the list build, or infinity if a
  // position is not finite or a grain left the container.
  struct KickPass {
    bool twice = false, check = false;
  };
  bool kick_range(double half_dt, std::size_t begin, std::size_t end, KickPass pass);
  // speed2: the largest squared speed of the drift, for the near list's travel bound. Both run
  // over blocks of at most kIntegrateBlock grains, so that the drift finds the kicked
  // velocities in L1.
  static constexpr std::size_t kIntegrateBlock = 512;
  double drift_range(double dt, std::size_t begin, std::size_t end, double& speed2);
  // Whether the law has a per-pair evaluator for the vectorised batch (contact/pair_batch.hpp),
  // which runs for one material.
  static constexpr bool kVectorisable = PairEvaluator<Law>;
  [[noreturn]] void report_bad_grain(const char* where) const;
  [[noreturn]] void report_deep_overlap() const;
  [[noreturn]] void fail(const std::string& what) const;
  // One slab's forces, chunk by chunk: screen the near list into a batch, the law over the batch
  // (evaluate_batch), its sums (sum_batch), then the chunk's grain-body contacts (body_contacts,
  // true if one is deeper than the guard allows).
  void force_slab(int slab, std::vector<BodyLoad>& slab_loads, std::uint8_t& deep, ContactBatch<History>& batch);
  // One own grain's contact with a body, for the load's fold over ranks (decomposed): its
  // place in the one-rank order (the grain's key, then its body-list entry), and what the
  // slab's load takes from it.
  struct BodyLoadRecord {
    std::uint64_t key;
    std::uint32_t entry;
    std::uint32_t slab;
    std::uint16_t body;
    Vec3 force_on_grain, lever;  // f_on_i and (p - o) x f_on_i
  };
  // What a slab's grain-body contacts leave besides the grains' loads: the slab's body loads,
  // the recorded body's contacts, and (decomposed) a record of each own grain's contact.
  struct BodyOutputs {
    std::vector<BodyLoad>& loads;
    std::vector<BodyContactRecord>* recorded = nullptr;
    std::vector<BodyLoadRecord>* decomposed = nullptr;
  };
  // Owners [first, last) of the chunk that starts at `chunk`: their pairs and body contacts
  // (true if one is deeper than the guard allows).
  bool force_owners(std::uint32_t chunk, std::uint32_t first, std::uint32_t last, double deep_pair, double deep_body,
                    BodyOutputs& outputs, ContactBatch<History>& batch);
  void sum_batch(const ContactBatch<History>& batch, std::uint32_t m);
  bool body_contacts(std::uint32_t chunk, std::uint32_t chunk_end, double deep_body, BodyOutputs& outputs);
  // Decomposed: the bodies' loads folded over every rank's records in the one-rank order.
  void fold_body_loads_over_ranks();
  void gather_recorded_contacts();  // the recorded body's contacts of every rank, in the one-rank order
  // The contact law over a batch of touching pairs (vectorised for one grain material).
  void evaluate_batch(ContactBatch<History>& batch, std::uint32_t n_contacts);
  ContactKinematics pair_kinematics(std::uint32_t i, std::uint32_t j, const Vec3& d, double r) const;
  ContactKinematics body_kinematics(std::uint32_t i, const Body& b, const SurfacePoint& s) const;

  Particles particles_;
  Domain domain_;
  std::vector<Body> bodies_;
  // Per body, its prescribed path (drive_body); an empty path: the body keeps its velocity.
  struct BodyDrive {
    BodyPath path;
    double start_time_s = 0.0;
    Vec3 start_origin;
  };
  std::vector<BodyDrive> body_drives_;
  void move_bodies(double dt);  // the drift of the bodies, along their paths or straight on
  LawTable<Law> laws_;
  EngineSettings settings_;
  double max_radius_ = 0.0;

  NeighborLists lists_;
  // The lists' standing against the grains. built: they hold the grains as they are (count and
  // order); histories_by_id: the histories wait in memory_ under grain ids (after edits or a
  // restore), to be put back at the next build, and the lists must not be read for them; drift:
  // what the last drift measured since the build, meaningful only when known (a rebuild, an
  // edit or a restore clears it, and the staleness must then be measured).
  struct ListState {
    bool built = false;
    bool histories_by_id = false;
    struct Drift {
      bool known = false;
      bool grains_moved = false;  // a grain has moved past half the skin
      bool bodies_moved = false;  // a body has moved past half the skin (the body lists alone are renewed)
    } drift;
  } list_state_;
  // The step's standing. forces_current: the grains' forces and torques belong to their current
  // positions (and the springs were advanced by that evaluation); kick_pending: the last step's
  // second half kick is not yet applied (only inside run(), see StateView; never between public
  // calls).
  struct StepState {
    bool forces_current = false;
    bool kick_pending = false;
  } step_state_;
  using StoredHistory = typename Law::StoredHistory;
  // The pairs the force loop screens, with their histories (zero if the pair does not touch),
  // and the arrays of the previous build, kept for the next one.
  NearList near_, spare_near_;
  std::vector<StoredHistory> pair_history_, spare_history_;
  std::vector<std::uint8_t> near_scratch_;  // a byte per Verlet entry for the near list's build
  // How far any grain can have moved since the near list's build: the drift's largest speed
  // times the time step, summed over the steps (so no per-grain origin is read each step).
  double near_travel_m_ = 0.0;
  std::uint64_t near_rebuilds_ = 0;
  std::vector<History> body_history_;
  ContactMemory<History> memory_;

  std::vector<BodyLoad> body_loads_;
  std::vector<std::vector<BodyLoad>> slab_loads_;
  // The recorded body's contacts (record_contacts_of): per slab while the forces run, then all
  // of them in slab order.
  int recorded_body_ = -1;
  std::vector<std::vector<BodyContactRecord>> slab_contacts_;
  std::vector<BodyContactRecord> body_contacts_;
  std::vector<std::uint8_t> slab_deep_;
  // Each grain's position and radius in one 32-byte record, so that a neighbour's costs one
  // cache line in the force loop, not four. Refilled at each list rebuild, kept by the drift.
  std::vector<PositionRadius> packed_position_;
  // Per near-list entry: its owner's place in its chunk of ContactBatch::kChunkGrains grains,
  // so the force loop can walk a chunk's entries in one flat loop.
  std::vector<std::uint8_t> owner_in_chunk_;
  std::vector<ContactBatch<History>> batches_;  // one per thread
  // Rest (classify_rest): a byte per grain, empty while rest is off.
  std::vector<std::uint8_t> resting_, still_owner_;
  // Grains at rest since the last near-list build, and the owners a near-list build copies.
  std::vector<std::uint8_t> rested_since_near_, unchanged_owner_;
  std::vector<std::uint8_t> touching_, entry_touches_;
  RestCubes rest_cubes_;
  std::size_t resting_count_ = 0;
  std::uint64_t resting_grain_steps_ = 0;
  // The slabs of each colour, and where each thread's share of them starts (team + 1 entries),
  // for the team and the lists they were shared out for.
  std::vector<int> colour_slabs_[2];
  std::vector<std::size_t> colour_share_[2];
  std::vector<SlabClaims> claims_[2];  // per colour, one per thread
  int shared_team_ = 0;
  std::uint64_t shared_rebuild_ = ~std::uint64_t{0};
  std::vector<double> thread_result_;           // per thread: the drift's or the kick's check
  std::vector<double> thread_speed2_;           // per thread: the drift's largest squared speed
  std::vector<std::uint8_t> thread_bad_kick_;   // per thread: a kicked velocity was not finite
  std::size_t batch_contacts_ = 0;              // the most list entries of any chunk
  double time_ = 0.0;
  std::uint64_t step_ = 0;
  std::uint64_t rebuilds_ = 0;
  std::uint64_t body_rebuilds_ = 0;
  // The previous body lists while they are renewed (kept to reuse their storage).
  std::vector<std::uint32_t> old_body_offsets_;
  std::vector<std::uint16_t> old_body_index_;
  std::vector<History> old_body_history_;
  struct Decomposition {
    Exchange* exchange = nullptr;  // null: not decomposed
    std::array<int, 2> parts{0, 0};  // the columns along x and y; {0, 0}: even_column_cut's
    bool balance_load = false;       // re-cut at each list build by grains and contacts
    bool split = false;            // the grains are split (after the first list build)
    std::vector<std::uint64_t> key;    // per local grain: its place in the one-rank order
    std::vector<std::uint8_t> ghost;   // per local grain
    std::vector<std::pair<std::size_t, std::size_t>> own_ranges;
    // own_ranges shared among the threads of a team of thread_team (kick and drift per grain,
    // so any share gives the same bits)
    int thread_team = 0;
    std::vector<std::vector<std::pair<std::size_t, std::size_t>>> thread_ranges;
    std::vector<std::vector<std::uint32_t>> send, receive;  // per rank: local grains, in order
    std::vector<std::vector<BodyLoadRecord>> body_records;  // per slab
    // The cut's halo, for the grid and cut it was made for: the ranks that see each cell as a
    // ghost (seers[seer_start[c] .. seer_start[c + 1]]), and this rank's ghost cells' owners.
    struct Halo {
      std::array<int, 3> dims{0, 0, 0};
      std::vector<int> slab_cuts, row_cuts;
      std::vector<std::uint32_t> seer_start;
      std::vector<int> seers;
      std::vector<int> ghost_owner;  // per cell; -1: not a ghost cell here
    } halo;
  } decomposition_;
};

template <class Law>
template <class Visitor>
void Engine<Law>::for_each_contact(Visitor&& visit) const {
  const std::size_t n = particles_.size();
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t k = near_.offsets[i]; k < near_.offsets[i + 1]; ++k) {
      const std::uint32_t j = near_.other[k];
      const Vec3 d = domain_.displacement(particles_.position(i), particles_.position(j));
      const double r = norm(d);
      if (r >= particles_.radius[i] + particles_.radius[j]) continue;
      visit(ContactRecord<Law>{i, ContactPartner::grain(j), pair_kinematics(i, j, d, r), widen_history<History>(pair_history_[k])});
    }
    for (std::uint32_t k = lists_.body_offsets[i]; k < lists_.body_offsets[i + 1]; ++k) {
      const Body& b = bodies_[lists_.body_index[k]];
      const SurfacePoint s = b.closest(particles_.position(i));
      if (s.distance >= particles_.radius[i]) continue;
      visit(ContactRecord<Law>{i, ContactPartner::body(lists_.body_index[k]),
                               body_kinematics(i, b, s), body_history_[k]});
    }
  }
}

}  // namespace intrude

namespace intrude {
extern template class Engine<HertzHistoryLaw>;
extern template class Engine<HertzMindlinLaw>;
}  // namespace intrude
