#include "capbench/baselines/pf_rrt.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighbors.h>
#include <ompl/util/Exception.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <sstream>

#include "capbench/baselines/global_sources.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/rng.hpp"
#include "capbench/worlds/safety.hpp"

namespace capbench {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

// PUTN's informed set (pf_rrt.hpp), shared by plan() and its sampler: inactive until
// plan() sees a first solution.
struct InformedSpheroid {
  bool active = false;
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();  // start and goal body centres
  double transverse_m = 0.0;
  unsigned drawn = 0;
};

// Uniform samples in the map's rectangle from our own generator (see pf_rrt.hpp), or in
// the informed spheroid once it is active (projected onto the plane; a point off the map
// is then rejected by the validity checker, as PUTN's fitPlane rejects it).
class SeededPlaneSampler final : public ob::StateSampler {
 public:
  SeededPlaneSampler(const ob::StateSpace* space, std::uint64_t seed, std::shared_ptr<InformedSpheroid> informed)
      : ob::StateSampler(space), gen_(seed), informed_(std::move(informed)) {
    const auto& b = space->as<ob::RealVectorStateSpace>()->getBounds();
    lo_[0] = b.low[0];
    lo_[1] = b.low[1];
    hi_[0] = b.high[0];
    hi_[1] = b.high[1];
  }
  void sampleUniform(ob::State* state) override {
    auto* s = state->as<ob::RealVectorStateSpace::StateType>();
    if (informed_ && informed_->active) {
      const double u1 = gen_.uniform(), u2 = gen_.uniform(), u3 = gen_.uniform();
      const Eigen::Vector3d p = pf_rrt_spheroid_point(informed_->a, informed_->b, informed_->transverse_m, u1, u2, u3);
      s->values[0] = p.x();
      s->values[1] = p.y();
      ++informed_->drawn;
      return;
    }
    s->values[0] = gen_.uniform(lo_[0], hi_[0]);
    s->values[1] = gen_.uniform(lo_[1], hi_[1]);
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    const auto* n = near->as<ob::RealVectorStateSpace::StateType>();
    auto* s = state->as<ob::RealVectorStateSpace::StateType>();
    for (int k = 0; k < 2; ++k)
      s->values[k] = std::clamp(gen_.uniform(n->values[k] - distance, n->values[k] + distance), lo_[k], hi_[k]);
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double stddev) override {
    const auto* m = mean->as<ob::RealVectorStateSpace::StateType>();
    auto* s = state->as<ob::RealVectorStateSpace::StateType>();
    for (int k = 0; k < 2; ++k) s->values[k] = std::clamp(gen_.normal(m->values[k], stddev), lo_[k], hi_[k]);
  }

 private:
  Rng gen_;
  std::shared_ptr<InformedSpheroid> informed_;
  double lo_[2], hi_[2];
};

// Exact nearest neighbours for RRT* in the plane, on a uniform grid of buckets of side
// `cell_m`. OMPL's k-nearest RRT* only ever connects or rewires a neighbour that is
// closer than the steer range (or the nearest node, which the steer puts at the range
// or nearer), so nearestK returns the k nearest among the nodes within `k_range_m`
// (the range, a hair more for the steered state's rounding) instead of the k nearest
// overall: RRT* makes the same choices from it, without costing and sorting the
// ~k_rrt log(n) far ones it would discard. With `fixed_radius_m` > 0, nearestR answers
// every query with the nodes within that radius, whatever radius it is asked for: OMPL's
// r-disc RRT* asks for min(range, its shrinking radius), PUTN's neighbourhood is a fixed
// 1 m beyond the 0.4 m steer. Results are sorted by distance, as GNAT's are. T is
// RRTstar::Motion*.
template <typename T>
class RangeGridNN final : public ompl::NearestNeighbors<T> {
 public:
  RangeGridNN(double x0, double y0, double x1, double y1, double cell_m, double k_range_m, double fixed_radius_m)
      : x0_(x0),
        y0_(y0),
        cell_(cell_m * (1.0 + 1e-6)),
        range2_(k_range_m * k_range_m * (1.0 + 1e-9)),
        fixed2_(fixed_radius_m > 0 ? fixed_radius_m * fixed_radius_m : -1.0) {
    nx_ = std::max(1, static_cast<int>(std::ceil((x1 - x0) / cell_)) + 1);
    ny_ = std::max(1, static_cast<int>(std::ceil((y1 - y0) / cell_)) + 1);
    cells_.resize(static_cast<std::size_t>(nx_) * ny_);
  }
  bool reportsSortedResults() const override { return true; }
  void clear() override {
    for (auto& c : cells_) c.clear();
    size_ = 0;
  }
  void add(const T& data) override {
    const double* p = xy(data);
    cells_[cell_of(p[0], p[1])].push_back(data);
    ++size_;
    if (on_add) on_add(data);
  }
  // Called with every element added (RRT* adds a motion once its parent and cost are set).
  std::function<void(const T&)> on_add;
  bool remove(const T& data) override {
    const double* p = xy(data);
    auto& c = cells_[cell_of(p[0], p[1])];
    const auto it = std::find(c.begin(), c.end(), data);
    if (it == c.end()) return false;
    c.erase(it);
    --size_;
    return true;
  }
  T nearest(const T& data) const override {
    const double* q = xy(data);
    const int ci = ix(q[0]), cj = iy(q[1]);
    T best{};
    double best2 = std::numeric_limits<double>::infinity();
    bool found = false;
    const int rings = std::max(nx_, ny_);
    for (int r = 0; r <= rings; ++r) {
      for (int j = cj - r; j <= cj + r; ++j) {
        if (j < 0 || j >= ny_) continue;
        const bool edge_row = j == cj - r || j == cj + r;
        for (int i = ci - r; i <= ci + r; i += (edge_row || r == 0) ? 1 : 2 * r) {
          if (i < 0 || i >= nx_) continue;
          for (const T& m : cells_[static_cast<std::size_t>(j) * nx_ + i]) {
            const double d2 = dist2(q, xy(m));
            if (d2 < best2) best2 = d2, best = m, found = true;
          }
        }
      }
      // Everything in ring r + 1 and beyond is at least r cells away from q.
      if (found && std::sqrt(best2) <= r * cell_) break;
    }
    if (!found) throw ompl::Exception("RangeGridNN", "no elements");
    return best;
  }
  void nearestK(const T& data, std::size_t k, std::vector<T>& nbh) const override {
    gather(data, range2_, k, nbh);
  }
  void nearestR(const T& data, double radius, std::vector<T>& nbh) const override {
    gather(data, fixed2_ > 0 ? fixed2_ : radius * radius, std::numeric_limits<std::size_t>::max(), nbh);
  }
  std::size_t size() const override { return size_; }
  void list(std::vector<T>& data) const override {
    data.clear();
    for (const auto& c : cells_) data.insert(data.end(), c.begin(), c.end());
  }

 private:
  static const double* xy(const T& m) { return m->state->template as<ob::RealVectorStateSpace::StateType>()->values; }
  static double dist2(const double* a, const double* b) {
    const double dx = a[0] - b[0], dy = a[1] - b[1];
    return dx * dx + dy * dy;
  }
  int ix(double x) const { return std::clamp(static_cast<int>(std::floor((x - x0_) / cell_)), 0, nx_ - 1); }
  int iy(double y) const { return std::clamp(static_cast<int>(std::floor((y - y0_) / cell_)), 0, ny_ - 1); }
  std::size_t cell_of(double x, double y) const { return static_cast<std::size_t>(iy(y)) * nx_ + ix(x); }
  // The nodes within sqrt(r2) of data, nearest first, at most k of them.
  void gather(const T& data, double r2, std::size_t k, std::vector<T>& nbh) const {
    const double* q = xy(data);
    const int reach = static_cast<int>(std::ceil(std::sqrt(r2) / cell_));
    const int ci = ix(q[0]), cj = iy(q[1]);
    found_.clear();
    for (int j = std::max(0, cj - reach); j <= std::min(ny_ - 1, cj + reach); ++j)
      for (int i = std::max(0, ci - reach); i <= std::min(nx_ - 1, ci + reach); ++i)
        for (const T& m : cells_[static_cast<std::size_t>(j) * nx_ + i]) {
          const double d2 = dist2(q, xy(m));
          if (d2 <= r2) found_.emplace_back(d2, m);
        }
    const auto by_distance = [](const std::pair<double, T>& a, const std::pair<double, T>& b) { return a.first < b.first; };
    if (found_.size() > k) {
      std::nth_element(found_.begin(), found_.begin() + static_cast<std::ptrdiff_t>(k), found_.end(), by_distance);
      found_.resize(k);
    }
    std::sort(found_.begin(), found_.end(), by_distance);
    nbh.clear();
    for (const auto& f : found_) nbh.push_back(f.second);
  }

  double x0_, y0_, cell_, range2_, fixed2_;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<T>> cells_;
  std::size_t size_ = 0;
  mutable std::vector<std::pair<double, T>> found_;
};

// RRT* whose goal-bias coin is seeded by us (rng_ is a protected member), optionally
// with the range-limited grid neighbours above (nn_ is protected too), and with what
// plan() needs to read of its tree: the best path to OMPL's goal region (bestGoalMotion_),
// or PUTN's goal candidates (goal_connection = putn).
class SeededRRTstar final : public og::RRTstar {
 public:
  SeededRRTstar(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::RRTstar(si) { rng_.setLocalSeed(seed); }
  void use_grid_neighbours(double x0, double y0, double x1, double y1, double cell_m, double k_range_m,
                           double fixed_radius_m) {
    grid_ = std::make_shared<RangeGridNN<Motion*>>(x0, y0, x1, y1, cell_m, k_range_m, fixed_radius_m);
    nn_ = grid_;
  }
  // PUTN's closeCheck: every motion that enters the tree with a parent (PUTN never checks
  // its root) is offered to `candidate`, which says whether it is a goal candidate and
  // the cost of its edge to the goal. Needs the grid neighbours.
  void record_goal_candidates(std::function<bool(const ob::State*, double&)> candidate) {
    grid_->on_add = [this, candidate = std::move(candidate)](Motion* const& m) {
      double edge = 0.0;
      if (m->parent && candidate(m->state, edge)) candidates_.push_back({m, edge});
    };
  }
  // PUTN's generatePath: the candidate of the least tree cost plus goal-edge cost (the
  // first such in the order they came), its current cost (infinite: none) and the goal
  // edge's cost.
  double best_candidate(const Motion** best, double* edge) const {
    double c = std::numeric_limits<double>::infinity();
    for (const auto& k : candidates_) {
      const double t = k.motion->cost.value() + k.edge;
      if (t < c) {
        c = t;
        if (best) *best = k.motion;
        if (edge) *edge = k.edge;
      }
    }
    return c;
  }
  double best_candidate_cost() const { return best_candidate(nullptr, nullptr); }
  // The states from the root to the best candidate (goal_connection = putn) or to OMPL's
  // best goal motion (tolerance); empty without a solution.
  std::vector<const ob::State*> best_states(bool putn, double* goal_edge_cost = nullptr) const {
    const Motion* m = nullptr;
    if (putn) best_candidate(&m, goal_edge_cost);
    else m = bestGoalMotion_;
    std::vector<const ob::State*> out;
    for (; m; m = m->parent) out.push_back(m->state);
    std::reverse(out.begin(), out.end());
    return out;
  }

 private:
  struct Candidate {
    const Motion* motion;
    double edge;
  };
  std::shared_ptr<RangeGridNN<Motion*>> grid_;
  std::vector<Candidate> candidates_;
};

// goal_connection = putn: OMPL's goal is never reached (the tree's way to the goal is
// read from the candidates), but it is still the goal-bias sample.
class UnreachedGoal final : public ob::GoalState {
 public:
  explicit UnreachedGoal(const ob::SpaceInformationPtr& si) : ob::GoalState(si) {}
  bool isSatisfied(const ob::State* st) const override { return isSatisfied(st, nullptr); }
  bool isSatisfied(const ob::State* st, double* distance) const override {
    if (distance) *distance = distanceGoal(st);
    return false;
  }
};

// PUTN's edge cost from the terrain's tau (cached per map sample: tau is a property of
// the grid sample a node rounds to, exactly as PUTN rounds its fit centre to a voxel).
class PutnObjective final : public ob::OptimizationObjective {
 public:
  PutnObjective(const ob::SpaceInformationPtr& si, const PfRrtTerrain& terrain)
      : ob::OptimizationObjective(si), terrain_(terrain) {
    description_ = "PUTN traversability edge cost";
  }
  ob::Cost stateCost(const ob::State*) const override { return identityCost(); }
  ob::Cost motionCost(const ob::State* a, const ob::State* b) const override {
    const double* p = a->as<ob::RealVectorStateSpace::StateType>()->values;
    const double* q = b->as<ob::RealVectorStateSpace::StateType>()->values;
    return ob::Cost(terrain_.edge_cost(p[0], p[1], q[0], q[1]));
  }

 private:
  const PfRrtTerrain& terrain_;
};

// edge_check = body: an edge is valid when its end is a valid node and the body
// lattice swept along it is clear (PfRrtTerrain::body_sweep_free). Symmetric, as
// OMPL's RRT* assumes in a symmetric space.
class BodyMotionValidator final : public ob::MotionValidator {
 public:
  BodyMotionValidator(ob::SpaceInformation* si, const PfRrtTerrain& terrain) : ob::MotionValidator(si), terrain_(terrain) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const double* p = s1->as<ob::RealVectorStateSpace::StateType>()->values;
    const double* q = s2->as<ob::RealVectorStateSpace::StateType>()->values;
    const bool ok = si_->isValid(s2) && terrain_.body_sweep_free(p[0], p[1], q[0], q[1]);
    if (ok) ++valid_;
    else ++invalid_;
    return ok;
  }
  // RRT* does not ask where the motion stops; report its start as the last valid state.
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last) const override {
    if (checkMotion(s1, s2)) return true;
    if (last.first) si_->copyState(last.first, s1);
    last.second = 0.0;
    return false;
  }

 private:
  const PfRrtTerrain& terrain_;
};

// The plane over the map with plan()'s validity checks: a state valid as a node, an
// edge valid by cfg.edge_check.
struct PlaneSpace {
  std::shared_ptr<ob::RealVectorStateSpace> space;
  ob::SpaceInformationPtr si;
};

PlaneSpace make_space(const TerrainMap& map, const PfRrtConfig& cfg, const PfRrtTerrain& terrain, double need,
                      std::uint64_t sampler_seed, std::shared_ptr<InformedSpheroid> informed = nullptr) {
  const auto& geo = map.geometry();
  PlaneSpace out;
  out.space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, geo.origin_x);
  bounds.setHigh(0, geo.x_max());
  bounds.setLow(1, geo.origin_y);
  bounds.setHigh(1, geo.y_max());
  out.space->setBounds(bounds);
  out.space->setStateSamplerAllocator([sampler_seed, informed](const ob::StateSpace* s) {
    return std::make_shared<SeededPlaneSampler>(s, sampler_seed, informed);
  });
  out.si = std::make_shared<ob::SpaceInformation>(out.space);
  if (cfg.edge_check == PfRrtEdgeCheck::kDisc) {
    out.si->setStateValidityChecker([&map, need](const ob::State* st) {
      const auto* s = st->as<ob::RealVectorStateSpace::StateType>();
      const double x = s->values[0], y = s->values[1];
      return std::isfinite(x) && std::isfinite(y) && map.contains(x, y) && map.clearance(x, y) > need;
    });
    out.si->setStateValidityCheckingResolution(cfg.check_resolution_m / out.space->getMaximumExtent());
  } else {
    out.si->setStateValidityChecker([&terrain](const ob::State* st) {
      const auto* s = st->as<ob::RealVectorStateSpace::StateType>();
      const double x = s->values[0], y = s->values[1];
      return std::isfinite(x) && std::isfinite(y) && terrain.node_valid(x, y);
    });
    out.si->setMotionValidator(std::make_shared<BodyMotionValidator>(out.si.get(), terrain));
  }
  out.si->setup();
  return out;
}

}  // namespace

const std::vector<std::pair<PfRrtNeighbours, std::string>>& pf_rrt_neighbours_names() {
  static const std::vector<std::pair<PfRrtNeighbours, std::string>> names = {{PfRrtNeighbours::kRadius, "radius"},
                                                                             {PfRrtNeighbours::kKNearest, "k_nearest"}};
  return names;
}

const std::vector<std::pair<PfRrtEdgeCheck, std::string>>& pf_rrt_edge_check_names() {
  static const std::vector<std::pair<PfRrtEdgeCheck, std::string>> names = {{PfRrtEdgeCheck::kBody, "body"},
                                                                            {PfRrtEdgeCheck::kDisc, "disc"}};
  return names;
}

const std::vector<std::pair<PfRrtBodyLattice, std::string>>& pf_rrt_body_lattice_names() {
  static const std::vector<std::pair<PfRrtBodyLattice, std::string>> names = {{PfRrtBodyLattice::kRobot, "robot"},
                                                                              {PfRrtBodyLattice::kPutn, "putn"}};
  return names;
}

const std::vector<std::pair<PfRrtEdgeLength, std::string>>& pf_rrt_edge_length_names() {
  static const std::vector<std::pair<PfRrtEdgeLength, std::string>> names = {{PfRrtEdgeLength::kSurface, "surface"},
                                                                             {PfRrtEdgeLength::kPlane, "plane"}};
  return names;
}

const std::vector<std::pair<PfRrtGoalConnection, std::string>>& pf_rrt_goal_connection_names() {
  static const std::vector<std::pair<PfRrtGoalConnection, std::string>> names = {
      {PfRrtGoalConnection::kTolerance, "tolerance"}, {PfRrtGoalConnection::kPutn, "putn"}};
  return names;
}

Eigen::Vector3d pf_rrt_spheroid_point(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double transverse_m,
                                      double u1, double u2, double u3) {
  const Eigen::Vector3d d = b - a;
  const double c_min = d.norm();
  const double c = std::max(transverse_m, c_min);
  // An orthonormal frame with e1 along a -> b (any e2, e3: the spheroid is round about e1).
  const Eigen::Vector3d e1 = c_min > 0 ? Eigen::Vector3d(d / c_min) : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d helper = std::abs(e1.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d e2 = helper.cross(e1).normalized();
  const Eigen::Vector3d e3 = e1.cross(e2);
  const double polar = std::acos(std::clamp(2.0 * u1 - 1.0, -1.0, 1.0));
  const double azimuth = 2.0 * M_PI * u2;
  const double r = std::cbrt(u3);
  const double major = 0.5 * c, minor = 0.5 * std::sqrt(std::max(0.0, c * c - c_min * c_min));
  return 0.5 * (a + b) + major * r * std::sin(polar) * std::cos(azimuth) * e1 +
         minor * r * std::sin(polar) * std::sin(azimuth) * e2 + minor * r * std::cos(polar) * e3;
}

PfRrtConfig PfRrtConfig::preset(const std::string& name, const std::string& prefix) {
  PfRrtConfig c;
  if (name == "putn") return c;
  if (name == "capbench") {
    c.preset_name = name;
    c.steer_m = 1.0;
    c.neighbours = PfRrtNeighbours::kKNearest;
    c.edge_check = PfRrtEdgeCheck::kDisc;
    c.edge_length = PfRrtEdgeLength::kPlane;
    c.traversability.window_rounding = WindowRounding::kRound;
    c.traversability.w_slope_per_deg = 1.0 / 35.0;
    c.traversability.spread_test = SpreadTest::kNone;
    return c;
  }
  if (name == "putn_real") {
    // PUTN's configuration for its real robot (putn_planning/config/for_real_scenarios/
    // general.yaml): the same rules, a gentler slope weight (tau reaches 1 on slope
    // alone at 33 deg, not 10), a larger fit window and a shorter step.
    c.preset_name = name;
    c.steer_m = 0.3;
    c.traversability.fit_radius_m = 0.6;
    c.traversability.w_total = 0.5;
    c.traversability.w_flatness = 2000.0;
    c.traversability.w_slope_per_deg = 0.03;
    c.traversability.w_sparsity = 0.2;
    c.traversability.ratio_max = 0.1;
    return c;
  }
  throw InputError("<cli>", prefix + ".preset",
                   "unknown preset '" + excerpt(name) + "' (known: putn, putn_real, capbench)");
}

void PfRrtConfig::fields(settings::Visitor& v) {
  using settings::above;
  using settings::closed;
  using settings::described;
  constexpr double inf = std::numeric_limits<double>::infinity();
  v.choice("preset", preset_name, preset_names(),
           described("the settings the others start from: PUTN's PF-RRT* (putn) or capbench's earlier form"));
  v.number("steer_m", steer_m, above("m", 0, inf, "RRT* range: a new node is at most this far from its nearest"));
  settings::enumeration(v, "neighbours", neighbours, pf_rrt_neighbours_names(),
                        described("parents and rewiring among every node within neighbour_radius_m (radius) or "
                                  "OMPL's k-nearest within steer_m (k_nearest)"));
  v.number("neighbour_radius_m", neighbour_radius_m,
           above("m", 0, inf, "neighbours = radius: radius of the neighbourhood (>= steer_m)"));
  v.number("goal_bias", goal_bias, closed("", 0, 1, "probability of sampling the goal"));
  v.integer("iterations", iterations, closed("", 1, inf, "RRT* iterations per query (the budget)"));
  v.flag("stop_at_first_solution", stop_at_first_solution,
         described("return the first exact solution instead of using the whole budget"));
  v.number("rewire_factor", rewire_factor, closed("", 1, inf, "neighbours = k_nearest: OMPL's k_rrt scale"));
  v.number("goal_tolerance_m", goal_tolerance_m,
           above("m", 0, inf,
                 "a node this close to the goal reaches it (2-D; goal_connection = putn: 3-D between body "
                 "centres, strictly closer; PUTN's goal_thre 1.0)"));
  settings::enumeration(v, "goal_connection", goal_connection, pf_rrt_goal_connection_names(),
                        described("how the tree reaches the goal: OMPL's goal region and a straight finish "
                                  "(tolerance) or PUTN's candidates within goal_tolerance_m chosen with their edge to "
                                  "the goal (putn)"));
  v.flag("informed", informed,
         described("once a solution exists, sample PUTN's spheroid (path length + informed_margin_m) instead of "
                   "the map, with no goal bias"));
  v.number("informed_margin_m", informed_margin_m,
           closed("m", 0, inf, "informed: added to the path's length for the spheroid's transverse diameter"));
  v.integer("slice_iterations", slice_iterations,
            closed("", 0, inf,
                   "> 0: stop at the end of the slice of this many iterations in which the first solution "
                   "appears (PUTN's 100 ms slices); 0: off"));
  settings::enumeration(v, "edge_check", edge_check, pf_rrt_edge_check_names(),
                        described("an edge is valid when the body lattice swept along it is clear (body) or a 2-D "
                                  "clearance disc along it is (disc)"));
  settings::enumeration(v, "body_lattice", body_lattice, pf_rrt_body_lattice_names(),
                        described("edge_check = body: the cross-section from the robot's body box (robot) or "
                                  "PUTN's 0.6 x 0.4 m at 0.7 m (putn)"));
  v.number("body_margin_m", body_margin_m, closed("m", 0, inf, "edge_check = body: added to the lattice's half-width"));
  v.integer("body_check_steps", body_check_steps,
            closed("", 1, 1000, "edge_check = body: lattice stations along an edge, minus one"));
  v.integer("body_lateral_points", body_lateral_points,
            closed("", 1, 100, "edge_check = body: lattice points across the body"));
  v.integer("body_vertical_points", body_vertical_points,
            closed("", 1, 100, "edge_check = body: lattice points along the ground normal"));
  settings::enumeration(v, "edge_length", edge_length, pf_rrt_edge_length_names(),
                        described("length in the edge cost: 3-D between the nodes' body centres (surface) or "
                                  "2-D (plane)"));
  v.number("clearance_margin_m", clearance_margin_m,
           closed("m", 0, inf, "edge_check = disc: added to the robot's circumscribed radius"));
  v.number("check_resolution_m", check_resolution_m,
           above("m", 0, inf, "edge_check = disc: spacing of validity checks along an edge"));
  v.number("path_spacing_m", path_spacing_m, above("m", 0, inf, "spacing of the returned poses"));
  v.flag("grid_neighbours", grid_neighbours,
         described("nearest neighbours from a grid (false: OMPL's GNAT, the same tree; k_nearest only)"));
  v.group("traversability", [this](settings::Visitor& g) { traversability.fields(g); });
}

void PfRrtConfig::set(const std::string& key, const std::string& value) {
  if (key == "preset") {
    *this = preset(value);
    return;
  }
  if (!settings::set(settings::of(*this), key, value, "<cli>", "pf_rrt."))
    settings::unknown_key(settings::of(*this), key, "<cli>", "pf_rrt.");
}

void PfRrtConfig::validate(const std::string& prefix) const {
  settings::validate(settings::of(*this), "<config>", prefix + ".");
  traversability.validate(prefix + ".traversability");
  if (goal_connection == PfRrtGoalConnection::kPutn && !grid_neighbours)
    throw InputError("<config>", prefix + ".grid_neighbours",
                     "= false: goal_connection = putn records its candidates through the grid");
  if (neighbours == PfRrtNeighbours::kRadius) {
    if (!grid_neighbours)
      throw InputError("<config>", prefix + ".grid_neighbours",
                       "= false: neighbours = radius needs the grid (GNAT answers OMPL's own radius)");
    if (!(neighbour_radius_m >= steer_m)) {
      std::ostringstream s;
      s << "= " << neighbour_radius_m << ": must be >= steer_m (" << steer_m << ") with neighbours = radius";
      throw InputError("<config>", prefix + ".neighbour_radius_m", s.str());
    }
  }
}

PfRrtBody pf_rrt_body(const RobotSpec& robot, const PfRrtConfig& cfg) {
  PfRrtBody b;
  if (cfg.body_lattice == PfRrtBodyLattice::kPutn) {
    // PUTN_classes.cpp, World::collisionFree: offsets 0.15 y, y = -2..2, and 0.1 z,
    // z = -2..2, about the node centre h_surf_car = 0.7 m up the normal.
    b.half_width_m = 0.3;
    b.centre_m = 0.7;
    b.half_height_m = 0.2;
  } else {
    b.half_width_m = 0.5 * robot.body_width;
    b.centre_m = 0.5 * (robot.ground_clearance + robot.body_height);
    b.half_height_m = 0.5 * (robot.body_height - robot.ground_clearance);
  }
  b.half_width_m += cfg.body_margin_m;
  return b;
}

PfRrtTerrain::PfRrtTerrain(const TerrainMap& map, const PfRrtConfig& cfg, const PfRrtBody& body)
    : map_(map),
      cfg_(cfg),
      body_(body),
      ox_(map.geometry().origin_x),
      oy_(map.geometry().origin_y),
      inv_res_(1.0 / map.geometry().resolution),
      nx_(map.geometry().nx),
      ny_(map.geometry().ny),
      h_(map.heightfield().data().data()) {
  const std::size_t n = static_cast<std::size_t>(map.geometry().nx) * map.geometry().ny;
  tau_.assign(n, -1.0f);
  normal_.assign(n, Eigen::Vector3d::UnitZ());
  const auto offsets = [](int count, double half) {
    std::vector<double> o(static_cast<std::size_t>(count), 0.0);
    for (int k = 0; k < count && count > 1; ++k) o[static_cast<std::size_t>(k)] = half * (2.0 * k / (count - 1) - 1.0);
    return o;
  };
  across_ = offsets(cfg_.body_lateral_points, body_.half_width_m);
  up_ = offsets(cfg_.body_vertical_points, body_.half_height_m);
}

std::size_t PfRrtTerrain::sample(double x, double y) const {
  const auto& g = map_.geometry();
  const int i = std::clamp(g.nearest_i(x), 0, g.nx - 1);
  const int j = std::clamp(g.nearest_j(y), 0, g.ny - 1);
  return static_cast<std::size_t>(j) * g.nx + i;
}

void PfRrtTerrain::fill(std::size_t c) const {
  const auto& g = map_.geometry();
  const int i = static_cast<int>(c % static_cast<std::size_t>(g.nx)), j = static_cast<int>(c / static_cast<std::size_t>(g.nx));
  const Traversability t = putn_traversability(map_, g.x_of(i), g.y_of(j), cfg_.traversability);
  tau_[c] = static_cast<float>(t.tau);
  normal_[c] = t.normal;
}

double PfRrtTerrain::tau(double x, double y) const {
  const std::size_t c = sample(x, y);
  if (tau_[c] < 0) fill(c);
  return tau_[c];
}

Eigen::Vector3d PfRrtTerrain::normal(double x, double y) const {
  const std::size_t c = sample(x, y);
  if (tau_[c] < 0) fill(c);
  return normal_[c];
}

Eigen::Vector3d PfRrtTerrain::node_centre(double x, double y) const {
  const double ground = map_.heightfield().data()[sample(x, y)];
  return Eigen::Vector3d(x, y, ground) + body_.centre_m * normal(x, y);
}

double PfRrtTerrain::edge_length(double x0, double y0, double x1, double y1) const {
  if (cfg_.edge_length == PfRrtEdgeLength::kSurface) return (node_centre(x1, y1) - node_centre(x0, y0)).norm();
  // As RealVectorStateSpace::distance computes it (the planner's earlier cost, to the bit).
  const double dx = x0 - x1, dy = y0 - y1;
  return std::sqrt(dx * dx + dy * dy);
}

double PfRrtTerrain::edge_cost(double x0, double y0, double x1, double y1) const {
  return putn_edge_cost(edge_length(x0, y0, x1, y1), tau(x0, y0), tau(x1, y1));
}

bool PfRrtTerrain::node_valid(double x, double y) const { return map_.contains(x, y) && !map_.is_obstacle(x, y); }

bool PfRrtTerrain::solid(const Eigen::Vector3d& p) const { return solid_at(p); }

// The sweep's inner loop: GridGeometry::contains and the nearest sample, inline.
inline bool PfRrtTerrain::cell_of(const Eigen::Vector3d& p, int* i, int* j) const {
  const double fx = (p.x() - ox_) * inv_res_, fy = (p.y() - oy_) * inv_res_;
  constexpr double eps = 1e-9;
  if (!(fx >= -eps && fy >= -eps && fx <= nx_ - 1 + eps && fy <= ny_ - 1 + eps)) return false;
  *i = std::min(nx_ - 1, static_cast<int>(std::max(0.0, fx) + 0.5));
  *j = std::min(ny_ - 1, static_cast<int>(std::max(0.0, fy) + 0.5));
  return true;
}

inline bool PfRrtTerrain::solid_at(const Eigen::Vector3d& p) const {
  int i = 0, j = 0;
  if (!cell_of(p, &i, &j)) return true;  // PUTN: off its grid is not free
  return p.z() < h_[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(i)];
}

bool PfRrtTerrain::body_sweep_free(double x0, double y0, double x1, double y1) const {
  const Eigen::Vector3d p0 = node_centre(x0, y0), p1 = node_centre(x1, y1);
  const Eigen::Vector3d n0 = normal(x0, y0), n1 = normal(x1, y1);
  const Eigen::Vector3d d = p1 - p0;
  const double len = d.norm();
  // PUTN's e_x, d - (d . e_z) d, is a multiple of the chord d: the lattice's "across"
  // axis is e_z x (chord direction), not normalised (as PUTN's), so it shortens where
  // the chord leaves the ground plane. A zero-length edge keeps +x.
  const Eigen::Vector3d ex = len > 0 ? Eigen::Vector3d(d / len) : Eigen::Vector3d::UnitX();
  const int steps = cfg_.body_check_steps;
  for (int s = 0; s <= steps; ++s) {
    const double f = static_cast<double>(s) / steps;
    const Eigen::Vector3d c = p0 + d * f;
    const Eigen::Vector3d ez = (n0 + (n1 - n0) * f).normalized();
    const Eigen::Vector3d ey = ez.cross(ex);
    for (double a : across_) {
      // The points c + a ey + b ez of one column, summed in that order (so to the bit).
      const Eigen::Vector3d col = c + a * ey;
      // Along a column x, y and z are monotonic in b, and so is the nearest sample: when
      // both ends of the column are on the grid at the same sample, so is every point,
      // and with e_z up the lowest point decides alone (the same answer, fewer lookups).
      int i0 = 0, j0 = 0, i1 = 0, j1 = 0;
      if (up_.size() > 2 && ez.z() > 0) {
        const Eigen::Vector3d bottom = col + up_.front() * ez, top = col + up_.back() * ez;
        if (cell_of(bottom, &i0, &j0) && cell_of(top, &i1, &j1) && i0 == i1 && j0 == j1) {
          if (bottom.z() < h_[static_cast<std::size_t>(j0) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(i0)])
            return false;
          continue;
        }
      }
      for (double b : up_)
        if (solid_at(col + b * ez)) return false;
    }
  }
  return true;
}

PfRrtStar::PfRrtStar(const RobotSpec& robot, PfRrtConfig cfg, std::uint64_t seed)
    : cfg_(std::move(cfg)),
      seed_(seed),
      robot_radius_(0.5 * std::hypot(robot.body_length, robot.body_width)),
      body_(pf_rrt_body(robot, cfg_)) {
  cfg_.validate();
  // OMPL prints progress on stdout, which would corrupt the CLI's JSON; its log level
  // is process-wide, and errors still get through.
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
}

double PfRrtStar::goal_clearance_m() const {
  return cfg_.edge_check == PfRrtEdgeCheck::kDisc ? robot_radius_ + cfg_.clearance_margin_m : body_.half_width_m;
}

bool PfRrtStar::edge_valid(const TerrainMap& map, double x0, double y0, double x1, double y1) const {
  const PfRrtTerrain terrain(map, cfg_, body_);
  const PlaneSpace ps = make_space(map, cfg_, terrain, robot_radius_ + cfg_.clearance_margin_m, 0);
  ob::ScopedState<ob::RealVectorStateSpace> a(ps.space), b(ps.space);
  a[0] = x0;
  a[1] = y0;
  b[0] = x1;
  b[1] = y1;
  return ps.si->isValid(a.get()) && ps.si->checkMotion(a.get(), b.get());
}

GlobalPlanResult PfRrtStar::plan(const TerrainMap& map, const Pose2& start, double goal_x, double goal_y) {
  stats_ = {};
  GlobalPlanResult res;
  res.path.spacing = cfg_.path_spacing_m;
  const auto& geo = map.geometry();
  const bool disc = cfg_.edge_check == PfRrtEdgeCheck::kDisc;
  const double need = robot_radius_ + cfg_.clearance_margin_m;
  const PfRrtTerrain terrain(map, cfg_, body_);
  auto where = [](const char* what, double x, double y) {
    std::ostringstream s;
    s << what << " (" << x << ", " << y << ")";
    return s.str();
  };
  for (int k = 0; k < 2; ++k) {
    const double x = k ? goal_x : start.x, y = k ? goal_y : start.y;
    const bool on_map = std::isfinite(x) && std::isfinite(y) && map.contains(x, y);
    const bool ok = on_map && (disc ? map.clearance(x, y) > need : terrain.node_valid(x, y));
    if (!ok) {
      res.status = PlanStatus::kInfeasibleStart;
      res.message = where(k ? "goal" : "start", x, y) +
                    (!on_map ? " is off the map"
                     : disc  ? " is closer to an obstacle than the robot radius plus pf_rrt.clearance_margin_m"
                             : " is on an obstacle sample");
      return res;
    }
  }

  const bool putn_goal = cfg_.goal_connection == PfRrtGoalConnection::kPutn;
  const auto informed = cfg_.informed ? std::make_shared<InformedSpheroid>() : nullptr;
  const PlaneSpace ps = make_space(map, cfg_, terrain, need, Rng::mix(seed_, 0x73616d70ull), informed);
  const auto& si = ps.si;
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<ob::RealVectorStateSpace> s0(ps.space), s1(ps.space);
  s0[0] = start.x;
  s0[1] = start.y;
  s1[0] = goal_x;
  s1[1] = goal_y;
  if (putn_goal) {
    pdef->addStartState(s0);
    auto goal = std::make_shared<UnreachedGoal>(si);
    goal->setState(s1);
    pdef->setGoal(goal);
  } else {
    pdef->setStartAndGoalStates(s0, s1, cfg_.goal_tolerance_m);
  }
  auto objective = std::make_shared<PutnObjective>(si, terrain);
  pdef->setOptimizationObjective(objective);
  const Eigen::Vector3d goal_centre = terrain.node_centre(goal_x, goal_y);

  auto planner = std::make_shared<SeededRRTstar>(si, static_cast<std::uint32_t>(Rng::mix(seed_, 0x676f616cull)));
  const bool radius = cfg_.neighbours == PfRrtNeighbours::kRadius;
  planner->setRange(cfg_.steer_m);
  planner->setGoalBias(cfg_.goal_bias);
  planner->setRewireFactor(cfg_.rewire_factor);
  planner->setKNearest(!radius);
  if (cfg_.grid_neighbours) {
    const double cell = radius ? std::max(cfg_.steer_m, cfg_.neighbour_radius_m) : cfg_.steer_m;
    planner->use_grid_neighbours(geo.origin_x, geo.origin_y, geo.x_max(), geo.y_max(), cell, cfg_.steer_m,
                                 radius ? cfg_.neighbour_radius_m : 0.0);
  }
  if (putn_goal) {
    // PUTN's closeCheck: strictly closer than goal_thre between the body centres, and a
    // valid edge to the goal; its cost is the edge's PUTN cost.
    const double tol = cfg_.goal_tolerance_m;
    const ob::State* goal_state = s1.get();
    planner->record_goal_candidates([&terrain, &si, &objective, goal_state, goal_centre, tol](const ob::State* st,
                                                                                          double& edge) {
      const double* p = st->as<ob::RealVectorStateSpace::StateType>()->values;
      if (!((terrain.node_centre(p[0], p[1]) - goal_centre).norm() < tol)) return false;
      if (!si->checkMotion(st, goal_state)) return false;
      edge = objective->motionCost(st, goal_state).value();
      return true;
    });
  }
  planner->setProblemDefinition(pdef);
  planner->setup();

  const unsigned budget = static_cast<unsigned>(cfg_.iterations);
  const bool first_only = cfg_.stop_at_first_solution;
  const unsigned slice = static_cast<unsigned>(cfg_.slice_iterations);
  int first_it = -1;
  double informed_cost = std::numeric_limits<double>::infinity();
  const auto solution_cost = [&]() {
    return putn_goal ? planner->best_candidate_cost() : planner->bestCost().value();
  };
  // The spheroid's transverse diameter: the current path's length between body centres,
  // its edge to the goal included (PUTN's path_.dis_, which ends on the target), plus the
  // margin.
  const auto update_spheroid = [&]() {
    const std::vector<const ob::State*> states = planner->best_states(putn_goal);
    double length = 0.0;
    Eigen::Vector3d prev = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < states.size(); ++k) {
      const double* p = states[k]->as<ob::RealVectorStateSpace::StateType>()->values;
      const Eigen::Vector3d c = terrain.node_centre(p[0], p[1]);
      if (k > 0) length += (c - prev).norm();
      prev = c;
    }
    if (!states.empty()) length += (goal_centre - prev).norm();
    informed->a = terrain.node_centre(start.x, start.y);
    informed->b = goal_centre;
    informed->transverse_m = length + cfg_.informed_margin_m;
    informed->active = true;
  };
  const ob::PlannerTerminationCondition ptc([&]() {
    const unsigned it = planner->numIterations();
    const double c = solution_cost();
    if (first_it < 0 && std::isfinite(c)) first_it = static_cast<int>(it);
    if (informed && std::isfinite(c) && c != informed_cost) {
      informed_cost = c;
      update_spheroid();
      planner->setGoalBias(0.0);  // PUTN samples only the spheroid once it has a path
    }
    // The end of the slice in which the first solution appeared (iterations (k-1) S + 1 .. k S).
    const bool slice_over = slice > 0 && first_it >= 0 &&
                            it >= (static_cast<unsigned>(first_it) + slice - 1) / slice * slice;
    return it >= budget || (first_only && first_it >= 0) || slice_over;
  });
  const ob::PlannerStatus st = planner->solve(ptc);
  stats_.iterations = planner->numIterations();
  stats_.first_solution_iteration = first_it;
  if (informed) {
    stats_.informed_samples = informed->drawn;
    stats_.informed_transverse_m = informed->active ? informed->transverse_m : 0.0;
  }
  if (putn_goal) {
    double goal_edge = 0.0;
    const std::vector<const ob::State*> states = planner->best_states(true, &goal_edge);
    if (states.empty()) {
      res.status = PlanStatus::kNoSolution;
      std::ostringstream s;
      s << "no node within pf_rrt.goal_tolerance_m = " << cfg_.goal_tolerance_m
        << " of the goal with a valid edge to it within pf_rrt.iterations = " << cfg_.iterations;
      res.message = s.str();
      return res;
    }
    std::vector<Pose2> pts;
    double cost = 0.0;
    for (std::size_t k = 0; k < states.size(); ++k) {
      const double* p = states[k]->as<ob::RealVectorStateSpace::StateType>()->values;
      pts.push_back({p[0], p[1], 0.0});
      if (k > 0) cost += objective->motionCost(states[k - 1], states[k]).value();
    }
    // PUTN's path always ends on the target; a candidate on the goal itself (a goal-bias
    // sample) adds no second point.
    if (std::hypot(goal_x - pts.back().x, goal_y - pts.back().y) > 1e-9) {
      cost += goal_edge;
      pts.push_back({goal_x, goal_y, 0.0});
    }
    stats_.cost = cost;
    stats_.waypoints = pts;
    res.path = resample_path(pts, cfg_.path_spacing_m);
    res.status = PlanStatus::kOk;
    return res;
  }
  if (st != ob::PlannerStatus::EXACT_SOLUTION) {
    res.status = PlanStatus::kNoSolution;
    std::ostringstream s;
    s << "no path to the goal within pf_rrt.iterations = " << cfg_.iterations << " (OMPL: " << st.asString() << ")";
    res.message = s.str();
    return res;
  }
  const auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
  std::vector<Pose2> pts;
  double cost = 0.0;
  for (std::size_t k = 0; k < path->getStateCount(); ++k) {
    const auto* s = path->getState(k)->as<ob::RealVectorStateSpace::StateType>();
    pts.push_back({s->values[0], s->values[1], 0.0});
    if (k > 0) cost += objective->motionCost(path->getState(k - 1), path->getState(k)).value();
  }
  // The tree ends within the goal tolerance; finish on the goal itself when that last
  // bit is free, so every source's path ends at the same point.
  const Pose2 last = pts.back();
  if (std::hypot(goal_x - last.x, goal_y - last.y) > 1e-9 && si->checkMotion(path->getState(path->getStateCount() - 1), s1.get())) {
    cost += objective->motionCost(path->getState(path->getStateCount() - 1), s1.get()).value();
    pts.push_back({goal_x, goal_y, 0.0});
  }
  stats_.cost = cost;
  stats_.waypoints = pts;
  res.path = resample_path(pts, cfg_.path_spacing_m);
  res.status = PlanStatus::kOk;
  return res;
}

}  // namespace capbench
