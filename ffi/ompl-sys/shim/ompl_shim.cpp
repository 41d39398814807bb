// Relay's extern "C" shim over the system OMPL. See ompl_shim.h for the contract.
//
// Every exported function body is wrapped by `guard`, which turns every C++ exception into a
// status code plus a message: nothing thrown by OMPL, Boost or the standard library ever
// crosses the C ABI.

#include "ompl_shim.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <ompl/config.h>
#include <ompl/util/Console.h>
#include <ompl/util/Exception.h>
#include <ompl/util/RandomNumbers.h>

#include <ompl/base/DiscreteMotionValidator.h>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/goals/GoalRegion.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/samplers/informed/PathLengthDirectInfSampler.h>
#include <ompl/base/samplers/informed/RejectionInfSampler.h>
#include <ompl/base/spaces/RealVectorStateProjections.h>
#include <ompl/tools/config/MagicConstants.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/StateSpace.h>
#include <ompl/base/terminationconditions/CostConvergenceTerminationCondition.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>

#include <ompl/geometric/planners/AnytimePathShortening.h>
#include <ompl/geometric/planners/cforest/CForest.h>
#include <ompl/geometric/planners/est/BiEST.h>
#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/est/ProjEST.h>
#include <ompl/geometric/planners/fmt/BFMT.h>
#include <ompl/geometric/planners/fmt/FMT.h>
#include <ompl/geometric/planners/informedtrees/ABITstar.h>
#include <ompl/geometric/planners/informedtrees/AITstar.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/kpiece/LBKPIECE1.h>
#include <ompl/geometric/planners/pdst/PDST.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/LazyPRMstar.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/prm/SPARS.h>
#include <ompl/geometric/planners/prm/SPARStwo.h>
#include <ompl/geometric/planners/quotientspace/QRRT.h>
#include <ompl/geometric/planners/rlrt/BiRLRT.h>
#include <ompl/geometric/planners/rlrt/RLRT.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/LBTRRT.h>
#include <ompl/geometric/planners/rrt/LazyRRT.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTXstatic.h>
#include <ompl/geometric/planners/rrt/RRTsharp.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/rrt/SORRTstar.h>
#include <ompl/geometric/planners/rrt/TRRT.h>
#include <ompl/geometric/planners/rrt/pRRT.h>
#include <ompl/geometric/planners/sbl/SBL.h>
#include <ompl/geometric/planners/sbl/pSBL.h>
#include <ompl/geometric/planners/sst/SST.h>
#include <ompl/geometric/planners/stride/STRIDE.h>

namespace ob = ompl::base;
namespace og = ompl::geometric;

static_assert(OMPL_MAJOR_VERSION == 1 && OMPL_MINOR_VERSION == 5,
              "ompl-sys is written against OMPL 1.5.x");
static_assert(ob::PlannerStatus::INVALID_START == OMPL_SHIM_PLANNER_INVALID_START &&
                  ob::PlannerStatus::INVALID_GOAL == OMPL_SHIM_PLANNER_INVALID_GOAL &&
                  ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE ==
                      OMPL_SHIM_PLANNER_UNRECOGNIZED_GOAL_TYPE &&
                  ob::PlannerStatus::TIMEOUT == OMPL_SHIM_PLANNER_TIMEOUT &&
                  ob::PlannerStatus::APPROXIMATE_SOLUTION ==
                      OMPL_SHIM_PLANNER_APPROXIMATE_SOLUTION &&
                  ob::PlannerStatus::EXACT_SOLUTION == OMPL_SHIM_PLANNER_EXACT_SOLUTION &&
                  ob::PlannerStatus::CRASH == OMPL_SHIM_PLANNER_CRASH &&
                  ob::PlannerStatus::ABORT == OMPL_SHIM_PLANNER_ABORT,
              "OMPL's PlannerStatus values changed");
static_assert(ompl::msg::LOG_DEV2 == OMPL_SHIM_LOG_DEV2 && ompl::msg::LOG_WARN == OMPL_SHIM_LOG_WARN &&
                  ompl::msg::LOG_NONE == OMPL_SHIM_LOG_NONE,
              "OMPL's LogLevel values changed");

namespace {

// ---- errors ---------------------------------------------------------------------------------

void write_msg(char *msg, size_t msg_len, const std::string &text) {
    if (msg == nullptr || msg_len == 0) return;
    size_t n = std::min(text.size(), msg_len - 1);
    std::memcpy(msg, text.data(), n);
    msg[n] = '\0';
}

struct ShimError {
    ompl_shim_status status;
    std::string message;
};

template <class F>
ompl_shim_status guard(char *msg, size_t msg_len, F &&body) noexcept {
    try {
        body();
        write_msg(msg, msg_len, "");
        return OMPL_SHIM_OK;
    } catch (const ShimError &e) {
        write_msg(msg, msg_len, e.message);
        return e.status;
    } catch (const ompl::Exception &e) {
        write_msg(msg, msg_len, std::string("OMPL exception: ") + e.what());
        return OMPL_SHIM_EXCEPTION;
    } catch (const std::exception &e) {
        write_msg(msg, msg_len, std::string("C++ exception: ") + e.what());
        return OMPL_SHIM_EXCEPTION;
    } catch (...) {
        write_msg(msg, msg_len, "unknown C++ exception");
        return OMPL_SHIM_UNKNOWN_EXCEPTION;
    }
}

[[noreturn]] void fail(ompl_shim_status status, const std::string &message) {
    throw ShimError{status, message};
}

void require(bool ok, const std::string &message) {
    if (!ok) fail(OMPL_SHIM_BAD_ARGUMENT, message);
}

// ---- seeding ----------------------------------------------------------------------------------
//
// OMPL seeds every ompl::RNG from one process-wide generator, and RNG::setSeed only works before
// the first RNG exists, so the process-wide seed cannot make two problems in one process (or two
// threads) reproducible. Instead every RNG a problem's planner, samplers, projection and
// simplifier use is re-seeded from the problem's own SeedSource with RNG::setLocalSeed, in an
// order that only depends on the sequence of calls on that problem.

class SeedSource {
public:
    explicit SeedSource(uint64_t seed) : gen_(seed) {}
    std::uint_fast32_t next() {
        std::lock_guard<std::mutex> lock(mutex_);
        std::uint_fast32_t s;
        do {
            s = static_cast<std::uint_fast32_t>(gen_() >> 33);
        } while (s == 0);
        return s;
    }

private:
    std::mutex mutex_;
    std::mt19937_64 gen_;
};

// Explicit instantiation may name private members ([temp.explicit]: access checking does not
// apply to names in explicit instantiations). This reaches the few RNGs OMPL keeps private.
template <class Tag>
struct Stolen {
    static typename Tag::type ptr;
};
template <class Tag>
typename Tag::type Stolen<Tag>::ptr;
template <class Tag, typename Tag::type P>
struct Steal {
    struct Init {
        Init() { Stolen<Tag>::ptr = P; }
    };
    static Init init;
};
template <class Tag, typename Tag::type P>
typename Steal<Tag, P>::Init Steal<Tag, P>::init;

struct InfSamplerRng {
    using type = ompl::RNG ob::PathLengthDirectInfSampler::*;
};
template struct Steal<InfSamplerRng, &ob::PathLengthDirectInfSampler::rng_>;
struct InfSamplerBase {
    using type = ob::StateSamplerPtr ob::PathLengthDirectInfSampler::*;
};
template struct Steal<InfSamplerBase, &ob::PathLengthDirectInfSampler::baseSampler_>;
template <class Motion>
struct DiscRng {
    using type = ompl::RNG og::Discretization<Motion>::*;
};
template struct Steal<DiscRng<og::KPIECE1::Motion>, &og::Discretization<og::KPIECE1::Motion>::rng_>;
template struct Steal<DiscRng<og::BKPIECE1::Motion>,
                      &og::Discretization<og::BKPIECE1::Motion>::rng_>;
template struct Steal<DiscRng<og::LBKPIECE1::Motion>,
                      &og::Discretization<og::LBKPIECE1::Motion>::rng_>;

// STRIDE keeps its tree in a GNAT whose pivots are chosen by GreedyKCenters' own RNG, and the
// tree's shape decides which motion STRIDE expands.
template <class M>
struct GnatPivots {
    using type = ompl::GreedyKCenters<M> ompl::NearestNeighborsGNAT<M>::*;
};
template struct Steal<GnatPivots<og::STRIDE::Motion *>,
                      &ompl::NearestNeighborsGNAT<og::STRIDE::Motion *>::pivotSelector_>;
template <class M>
struct KCentersRng {
    using type = ompl::RNG ompl::GreedyKCenters<M>::*;
};
template struct Steal<KCentersRng<og::STRIDE::Motion *>,
                      &ompl::GreedyKCenters<og::STRIDE::Motion *>::rng_>;
// QRRT's levels (QuotientSpaceGraph) each keep an RNG.
struct QuotientRng {
    using type = ompl::RNG og::QuotientSpaceGraph::*;
};
template struct Steal<QuotientRng, &og::QuotientSpaceGraph::rng_>;

// A RealVectorStateSampler whose RNG comes from the problem's SeedSource.
class SeededSampler : public ob::RealVectorStateSampler {
public:
    SeededSampler(const ob::StateSpace *space, std::uint_fast32_t seed)
        : ob::RealVectorStateSampler(space) {
        rng_.setLocalSeed(seed);
    }
};

// A CompoundStateSampler (one sampler per part, weighted as OMPL's own compound sampler) whose
// RNG comes from the problem's SeedSource; the parts' samplers come from their spaces'
// (seeded) allocators.
class SeededCompoundSampler : public ob::CompoundStateSampler {
public:
    SeededCompoundSampler(const ob::CompoundStateSpace *space, std::uint_fast32_t seed)
        : ob::CompoundStateSampler(space) {
        rng_.setLocalSeed(seed);
        double sum = 0.0;
        for (unsigned int i = 0; i < space->getSubspaceCount(); ++i)
            sum += space->getSubspaceWeight(i);
        for (unsigned int i = 0; i < space->getSubspaceCount(); ++i) {
            double w = sum < std::numeric_limits<double>::epsilon()
                           ? 1.0
                           : space->getSubspaceWeight(i) / sum;
            addSampler(space->getSubspace(i)->allocStateSampler(), w);
        }
    }
};

// Path length, with informed samplers whose RNGs come from the problem's SeedSource.
class SeededPathLength : public ob::PathLengthOptimizationObjective {
public:
    SeededPathLength(const ob::SpaceInformationPtr &si, std::shared_ptr<SeedSource> seeds)
        : ob::PathLengthOptimizationObjective(si), seeds_(std::move(seeds)) {}

    ob::InformedSamplerPtr allocInformedStateSampler(const ob::ProblemDefinitionPtr &pdef,
                                                     unsigned int maxCalls) const override {
        // OMPL's direct ellipsoid sampler supports R^n, SE(2) and SE(3) only (and throws,
        // possibly in a planner's own thread, otherwise): a compound space of arms gets the
        // rejection sampler, whose base sampler comes from the space's seeded allocator.
        if (si_->getStateSpace()->isCompound())
            return std::make_shared<ob::RejectionInfSampler>(pdef, maxCalls);
        auto sampler = std::make_shared<ob::PathLengthDirectInfSampler>(pdef, maxCalls);
        ((*sampler).*Stolen<InfSamplerRng>::ptr).setLocalSeed(seeds_->next());
        ob::StateSamplerPtr &base = (*sampler).*Stolen<InfSamplerBase>::ptr;
        base = std::make_shared<SeededSampler>(si_->getStateSpace().get(), seeds_->next());
        return sampler;
    }

private:
    std::shared_ptr<SeedSource> seeds_;
};

// A planner whose own RNG member (protected or public in OMPL) is re-seeded after construction.
template <class P>
class Seeded final : public P {
public:
    template <class... A>
    explicit Seeded(SeedSource &seeds, A &&...args) : P(std::forward<A>(args)...), seeds_(seeds) {
        reseed_own(seeds, 0);
        reseed_extra(seeds);
    }

    // Structures allocated in setup() may hold RNGs of their own.
    void setup() override {
        P::setup();
        reseed_after_setup(seeds_);
    }

private:
    template <class Self = Seeded>
    auto reseed_own(SeedSource &seeds, int)
        -> decltype(std::declval<Self &>().rng_.setLocalSeed(1u), void()) {
        this->rng_.setLocalSeed(seeds.next());
    }
    void reseed_own(SeedSource &, long) {}

    void reseed_extra(SeedSource &seeds);
    void reseed_after_setup(SeedSource &) {}

    SeedSource &seeds_;  // owned by the problem, which outlives its planner
};

template <>
void Seeded<og::STRIDE>::reseed_after_setup(SeedSource &seeds) {
    using M = og::STRIDE::Motion *;
    if (tree_) ((*tree_).*Stolen<GnatPivots<M>>::ptr.*Stolen<KCentersRng<M>>::ptr).setLocalSeed(seeds.next());
}
template <>
void Seeded<og::QRRT>::reseed_extra(SeedSource &seeds) {
    for (og::QuotientSpace *level : quotientSpaces_)
        if (auto *graph = dynamic_cast<og::QuotientSpaceGraph *>(level))
            ((*graph).*Stolen<QuotientRng>::ptr).setLocalSeed(seeds.next());
}

template <class P>
void Seeded<P>::reseed_extra(SeedSource &) {}
template <>
void Seeded<og::KPIECE1>::reseed_extra(SeedSource &seeds) {
    (disc_.*Stolen<DiscRng<og::KPIECE1::Motion>>::ptr).setLocalSeed(seeds.next());
}
template <>
void Seeded<og::BKPIECE1>::reseed_extra(SeedSource &seeds) {
    (dStart_.*Stolen<DiscRng<og::BKPIECE1::Motion>>::ptr).setLocalSeed(seeds.next());
    (dGoal_.*Stolen<DiscRng<og::BKPIECE1::Motion>>::ptr).setLocalSeed(seeds.next());
}
template <>
void Seeded<og::LBKPIECE1>::reseed_extra(SeedSource &seeds) {
    (dStart_.*Stolen<DiscRng<og::LBKPIECE1::Motion>>::ptr).setLocalSeed(seeds.next());
    (dGoal_.*Stolen<DiscRng<og::LBKPIECE1::Motion>>::ptr).setLocalSeed(seeds.next());
}

class SeededSimplifier : public og::PathSimplifier {
public:
    SeededSimplifier(const ob::SpaceInformationPtr &si, const ob::GoalPtr &goal,
                     std::uint_fast32_t seed)
        : og::PathSimplifier(si, goal) {
        rng_.setLocalSeed(seed);
    }
};

// ---- the planner registry -------------------------------------------------------------------

using Factory = std::function<ob::PlannerPtr(const ob::SpaceInformationPtr &, SeedSource &)>;

template <class P>
Factory factory() {
    return [](const ob::SpaceInformationPtr &si, SeedSource &seeds) -> ob::PlannerPtr {
        return std::make_shared<Seeded<P>>(seeds, si);
    };
}

struct PlannerEntry {
    const char *name;
    Factory make;
};

const std::vector<PlannerEntry> &registry() {
    static const std::vector<PlannerEntry> planners = {
        {"AnytimePathShortening", factory<og::AnytimePathShortening>()},
        {"CForest", factory<og::CForest>()},
        {"EST", factory<og::EST>()},
        {"BiEST", factory<og::BiEST>()},
        {"ProjEST", factory<og::ProjEST>()},
        {"FMT", factory<og::FMT>()},
        {"BFMT", factory<og::BFMT>()},
        {"BITstar", factory<og::BITstar>()},
        {"ABITstar", factory<og::ABITstar>()},
        {"AITstar", factory<og::AITstar>()},
        {"KPIECE1", factory<og::KPIECE1>()},
        {"BKPIECE1", factory<og::BKPIECE1>()},
        {"LBKPIECE1", factory<og::LBKPIECE1>()},
        {"PDST", factory<og::PDST>()},
        {"PRM", factory<og::PRM>()},
        {"PRMstar", factory<og::PRMstar>()},
        {"LazyPRM", factory<og::LazyPRM>()},
        {"LazyPRMstar", factory<og::LazyPRMstar>()},
        {"SPARS", factory<og::SPARS>()},
        {"SPARStwo", factory<og::SPARStwo>()},
        {"QRRT",
         [](const ob::SpaceInformationPtr &si, SeedSource &seeds) -> ob::PlannerPtr {
             // One quotient level: the whole space (Relay's problems have no simplifications).
             std::vector<ob::SpaceInformationPtr> levels{si};
             return std::make_shared<Seeded<og::QRRT>>(seeds, levels, "QRRT");
         }},
        {"RLRT", factory<og::RLRT>()},
        {"BiRLRT", factory<og::BiRLRT>()},
        {"RRT", factory<og::RRT>()},
        {"RRTConnect", factory<og::RRTConnect>()},
        {"RRTstar", factory<og::RRTstar>()},
        {"RRTsharp", factory<og::RRTsharp>()},
        {"RRTXstatic", factory<og::RRTXstatic>()},
        {"InformedRRTstar", factory<og::InformedRRTstar>()},
        {"SORRTstar", factory<og::SORRTstar>()},
        {"LBTRRT", factory<og::LBTRRT>()},
        {"LazyRRT", factory<og::LazyRRT>()},
        {"TRRT", factory<og::TRRT>()},
        {"BiTRRT", factory<og::BiTRRT>()},
        {"pRRT", factory<og::pRRT>()},
        {"SBL", factory<og::SBL>()},
        {"pSBL", factory<og::pSBL>()},
        {"SST", factory<og::SST>()},
        {"STRIDE", factory<og::STRIDE>()},
    };
    return planners;
}

struct Unsupported {
    const char *name;
    const char *reason;
};

const Unsupported kUnsupported[] = {
    {"LightningRetrieveRepair", "needs an experience database (OMPL's Lightning framework)"},
    {"ThunderRetrieveRepair", "needs an experience database (OMPL's Thunder framework)"},
    {"TSRRT", "needs a task-space configuration (TaskSpaceConfig)"},
    {"VFRRT", "needs a vector field over the state space"},
    {"XXL", "needs a workspace decomposition (XXLDecomposition)"},
    {"LazyLBTRRT",
     "aborts inside OMPL 1.5.2: Debian builds OMPL with assertions on, and LPAstarOnGraph::"
     "removeEdge fails its `v != source_->getId()` assertion on ordinary problems"},
};

// ---- logging -----------------------------------------------------------------------------------

class CallbackOutputHandler : public ompl::msg::OutputHandler {
public:
    explicit CallbackOutputHandler(ompl_shim_log_fn fn) : fn_(fn) {}
    void log(const std::string &text, ompl::msg::LogLevel level, const char *filename,
             int line) override {
        if (fn_ != nullptr) fn_(static_cast<int>(level), text.c_str(), filename, line);
    }

private:
    ompl_shim_log_fn fn_;
};

class SilentOutputHandler : public ompl::msg::OutputHandler {
public:
    void log(const std::string &, ompl::msg::LogLevel, const char *, int) override {}
};

}  // namespace

// ---- the problem --------------------------------------------------------------------------------

struct ompl_shim_problem {
    size_t dim = 0;
    // Empty: one RealVectorStateSpace of `dim` dimensions. Else a CompoundStateSpace of one
    // RealVectorStateSpace per part, of these dimensions (summing to `dim`), in this order.
    std::vector<size_t> parts;
    std::vector<double> lower, upper;  // all parts' bounds, flat
    std::shared_ptr<SeedSource> seeds;
    ob::StateSpacePtr space;
    ob::SpaceInformationPtr si;
    ob::ProblemDefinitionPtr pdef;
    ob::PlannerPtr planner;
    std::string planner_name;
    bool objective_set = false;
    bool has_start = false;
    bool has_goal = false;
    bool projection_installed = false;

    std::atomic<bool> aborted{false};
    ompl_shim_state_validity_fn validity_fn = nullptr;
    void *validity_user = nullptr;
    ompl_shim_motion_validity_fn motion_fn = nullptr;
    void *motion_user = nullptr;
    ompl_shim_goal_distance_fn goal_fn = nullptr;
    void *goal_user = nullptr;

    std::unique_ptr<og::PathGeometric> path;

    // The state's values, flat (all parts in order), into out (dim values).
    void copy_out(const ob::State *s, double *out) const {
        if (parts.empty()) {
            const double *v = s->as<ob::RealVectorStateSpace::StateType>()->values;
            std::copy(v, v + dim, out);
            return;
        }
        const auto *c = s->as<ob::CompoundState>();
        for (size_t i = 0, at = 0; i < parts.size(); at += parts[i], ++i) {
            const double *v = c->components[i]->as<ob::RealVectorStateSpace::StateType>()->values;
            std::copy(v, v + parts[i], out + at);
        }
    }

    // Sets the state from dim flat values.
    void copy_in(ob::State *s, const double *q) const {
        if (parts.empty()) {
            std::copy(q, q + dim, s->as<ob::RealVectorStateSpace::StateType>()->values);
            return;
        }
        auto *c = s->as<ob::CompoundState>();
        for (size_t i = 0, at = 0; i < parts.size(); at += parts[i], ++i)
            std::copy(q + at, q + at + parts[i],
                      c->components[i]->as<ob::RealVectorStateSpace::StateType>()->values);
    }
};

namespace {

// A state's values as one flat array, for the callbacks: the state's own array in a plain
// space (no copy); in a compound space the parts copied into a buffer on the stack (up to
// kInline dimensions) or into one of this thread's two spill buffers (beyond), so no call
// allocates (a spill buffer grows once per thread).
class Flat {
public:
    static constexpr size_t kInline = 128;
    Flat(const ompl_shim_problem *p, const ob::State *s, int slot) {
        if (p->parts.empty()) {
            data_ = s->as<ob::RealVectorStateSpace::StateType>()->values;
            return;
        }
        double *buf = inline_;
        if (p->dim > kInline) {
            static thread_local std::vector<double> spill[2];
            std::vector<double> &v = spill[slot & 1];
            if (v.size() < p->dim) v.resize(p->dim);
            buf = v.data();
        }
        p->copy_out(s, buf);
        data_ = buf;
    }
    Flat(const Flat &) = delete;
    Flat &operator=(const Flat &) = delete;
    const double *data() const { return data_; }

private:
    double inline_[kInline];
    const double *data_ = nullptr;
};

}  // namespace

namespace {

class CallbackValidityChecker : public ob::StateValidityChecker {
public:
    CallbackValidityChecker(ob::SpaceInformation *si, ompl_shim_problem *p)
        : ob::StateValidityChecker(si), p_(p) {}
    bool isValid(const ob::State *state) const override {
        if (p_->aborted.load(std::memory_order_relaxed)) return false;
        Flat q(p_, state, 0);
        int r = p_->validity_fn(p_->validity_user, q.data(), p_->dim);
        if (r < 0) p_->aborted.store(true);
        return r > 0;
    }

private:
    ompl_shim_problem *p_;
};

class CallbackMotionValidator : public ob::MotionValidator {
public:
    CallbackMotionValidator(ob::SpaceInformation *si, ompl_shim_problem *p)
        : ob::MotionValidator(si), p_(p) {}

    bool checkMotion(const ob::State *s1, const ob::State *s2) const override {
        if (p_->aborted.load(std::memory_order_relaxed)) return false;
        Flat a(p_, s1, 0), b(p_, s2, 1);
        int r = p_->motion_fn(p_->motion_user, a.data(), b.data(), p_->dim, nullptr);
        return count(r);
    }

    bool checkMotion(const ob::State *s1, const ob::State *s2,
                     std::pair<ob::State *, double> &lastValid) const override {
        if (p_->aborted.load(std::memory_order_relaxed)) {
            lastValid.second = 0.0;
            if (lastValid.first != nullptr) si_->copyState(lastValid.first, s1);
            return false;
        }
        double t = 0.0;
        Flat a(p_, s1, 0), b(p_, s2, 1);
        int r = p_->motion_fn(p_->motion_user, a.data(), b.data(), p_->dim, &t);
        if (count(r)) return true;
        if (!std::isfinite(t)) t = 0.0;
        t = std::clamp(t, 0.0, 1.0);
        if (lastValid.first != nullptr) si_->getStateSpace()->interpolate(s1, s2, t, lastValid.first);
        lastValid.second = t;
        return false;
    }

private:
    bool count(int r) const {
        if (r < 0) p_->aborted.store(true);
        if (r > 0) {
            ++valid_;
            return true;
        }
        ++invalid_;
        return false;
    }
    ompl_shim_problem *p_;
};

class CallbackGoalRegion : public ob::GoalRegion {
public:
    CallbackGoalRegion(const ob::SpaceInformationPtr &si, ompl_shim_problem *p)
        : ob::GoalRegion(si), p_(p) {}
    double distanceGoal(const ob::State *st) const override {
        if (p_->aborted.load(std::memory_order_relaxed)) return std::numeric_limits<double>::infinity();
        Flat q(p_, st, 0);
        double d = p_->goal_fn(p_->goal_user, q.data(), p_->dim);
        if (std::isnan(d)) {
            p_->aborted.store(true);
            return std::numeric_limits<double>::infinity();
        }
        return d;
    }

private:
    ompl_shim_problem *p_;
};

void require_problem(const ompl_shim_problem *p) { require(p != nullptr, "null problem handle"); }

void require_state(const ompl_shim_problem *p, const double *q, size_t dim, const char *what) {
    require(q != nullptr, std::string(what) + ": null state");
    if (dim != p->dim) {
        fail(OMPL_SHIM_BAD_ARGUMENT, std::string(what) + ": the state has " + std::to_string(dim) +
                                         " values, the space has " + std::to_string(p->dim) +
                                         " dimensions");
    }
    for (size_t i = 0; i < dim; ++i) {
        if (!std::isfinite(q[i])) {
            fail(OMPL_SHIM_BAD_ARGUMENT,
                 std::string(what) + ": value " + std::to_string(i) + " is not finite");
        }
    }
}

void require_planner(const ompl_shim_problem *p) {
    if (!p->planner) fail(OMPL_SHIM_NOT_READY, "no planner has been set");
}

// A linear projection of the flat values of a compound state (OMPL's RealVector projections
// read a RealVectorStateSpace's array and have no counterpart for a compound space).
class FlatLinearProjection : public ob::ProjectionEvaluator {
public:
    FlatLinearProjection(const ompl_shim_problem *p, Eigen::MatrixXd m)
        : ob::ProjectionEvaluator(p->space.get()), p_(p), m_(std::move(m)) {}
    unsigned int getDimension() const override { return static_cast<unsigned int>(m_.rows()); }
    void project(const ob::State *state, Eigen::Ref<Eigen::VectorXd> projection) const override {
        Flat q(p_, state, 0);
        projection = m_ * Eigen::Map<const Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(p_->dim));
    }

private:
    const ompl_shim_problem *p_;
    Eigen::MatrixXd m_;
};

// Registers the projection given by m: OMPL's linear projection in a plain space, the flat one
// in a compound space. Its bounds are exact — the image of the joint box under m — and its
// cell sizes a twentieth of their extents (OMPL's PROJECTION_DIMENSION_SPLITS), so that
// setting it up samples nothing: OMPL would otherwise estimate the bounds from 100 sampled
// states in every setup, a fixed cost larger than a whole easy query's planning.
void register_projection(ompl_shim_problem *p, const Eigen::MatrixXd &m) {
    ob::ProjectionEvaluatorPtr proj;
    if (p->parts.empty())
        proj = std::make_shared<ob::RealVectorLinearProjectionEvaluator>(p->space.get(), m);
    else
        proj = std::make_shared<FlatLinearProjection>(p, m);
    auto rows = static_cast<unsigned int>(m.rows());
    ob::RealVectorBounds bounds(rows);
    std::vector<double> cells(rows);
    for (unsigned int i = 0; i < rows; ++i) {
        double lo = 0.0, hi = 0.0;
        for (Eigen::Index j = 0; j < m.cols(); ++j) {
            double a = m(i, j) * p->lower[static_cast<size_t>(j)];
            double b = m(i, j) * p->upper[static_cast<size_t>(j)];
            lo += std::min(a, b);
            hi += std::max(a, b);
        }
        if (!(hi > lo)) hi = lo + 1.0;  // a zero row: any positive extent
        bounds.setLow(i, lo);
        bounds.setHigh(i, hi);
        cells[i] = (hi - lo) / ompl::magic::PROJECTION_DIMENSION_SPLITS;
    }
    proj->setBounds(bounds);
    proj->setCellSizes(cells);
    p->space->registerDefaultProjection(proj);
    proj->setup();
    p->projection_installed = true;
}

// OMPL's default projection for a RealVectorStateSpace, re-created with its randomness drawn
// from the problem's seeds: above two dimensions a random linear projection to
// max(2, ceil(log(dim))) dimensions (as OMPL does); up to two dimensions the identity, as a
// linear projection, because OMPL 1.5.2's RealVectorIdentityProjectionEvaluator copies bytes
// as if they were elements and trips an Eigen assertion (an abort) in every projection-based
// planner (KPIECE1, ProjEST, SBL, PDST, STRIDE, ...) in 1-D and 2-D.
void install_seeded_projection(ompl_shim_problem *p) {
    if (p->projection_installed) return;
    unsigned int from = static_cast<unsigned int>(p->dim);
    Eigen::MatrixXd m;
    if (from <= 2) {
        m = Eigen::MatrixXd::Identity(from, from);
        register_projection(p, m);
        return;
    }
    unsigned int to = std::max(2u, static_cast<unsigned int>(std::ceil(std::log(double(from)))));
    ompl::RNG rng(p->seeds->next());
    m.resize(to, from);
    for (unsigned int i = 0; i < to; ++i)
        for (unsigned int j = 0; j < from; ++j) m(i, j) = rng.gaussian01();
    for (unsigned int i = 0; i < to; ++i) {  // Gram-Schmidt on the rows
        for (unsigned int k = 0; k < i; ++k) m.row(i) -= m.row(i).dot(m.row(k)) * m.row(k);
        m.row(i).normalize();
    }
    for (unsigned int j = 0; j < from; ++j) {
        double scale = p->upper[j] - p->lower[j];
        if (std::fabs(scale) > std::numeric_limits<double>::epsilon()) m.col(j) /= scale;
    }
    register_projection(p, m);
}

// Sets an objective's cost threshold to "anything goes" and restores it on scope exit.
class ThresholdRestore {
public:
    explicit ThresholdRestore(ob::OptimizationObjectivePtr obj)
        : obj_(std::move(obj)), saved_(obj_->getCostThreshold()) {
        obj_->setCostThreshold(obj_->infiniteCost());
    }
    ~ThresholdRestore() { obj_->setCostThreshold(saved_); }
    ThresholdRestore(const ThresholdRestore &) = delete;
    ThresholdRestore &operator=(const ThresholdRestore &) = delete;

private:
    ob::OptimizationObjectivePtr obj_;
    ob::Cost saved_;
};

enum class ParamKind { Real, Signed, Unsigned, Bool, Other };

template <class... T>
bool is_one_of(ob::GenericParam *g) {
    return ((dynamic_cast<ob::SpecificParam<T> *>(g) != nullptr) || ...);
}

ParamKind param_kind(const ob::GenericParamPtr &param) {
    ob::GenericParam *g = param.get();
    if (is_one_of<double, float, long double>(g)) return ParamKind::Real;
    if (is_one_of<int, long, long long, short>(g)) return ParamKind::Signed;
    if (is_one_of<unsigned int, unsigned long, unsigned long long, unsigned short>(g))
        return ParamKind::Unsigned;
    if (is_one_of<bool>(g)) return ParamKind::Bool;
    return ParamKind::Other;
}

bool parses_as(ParamKind kind, const std::string &text) {
    const char *begin = text.c_str();
    char *end = nullptr;
    errno = 0;
    switch (kind) {
        case ParamKind::Real: {
            double v = std::strtod(begin, &end);
            return !text.empty() && *end == '\0' && errno == 0 && std::isfinite(v);
        }
        case ParamKind::Signed:
            std::strtoll(begin, &end, 10);
            return !text.empty() && *end == '\0' && errno == 0;
        case ParamKind::Unsigned:
            std::strtoull(begin, &end, 10);
            return !text.empty() && text.find('-') == std::string::npos && *end == '\0' &&
                   errno == 0;
        case ParamKind::Bool:
            return text == "0" || text == "1" || text == "true" || text == "false";
        case ParamKind::Other:
            return true;
    }
    return true;
}

std::string param_records(const ob::ParamSet &params) {
    std::string out;
    for (const auto &kv : params.getParams()) {
        out += kv.first;
        out += '\x1f';
        out += kv.second->getValue();
        out += '\x1f';
        out += kv.second->getRangeSuggestion();
        out += '\x1e';
    }
    return out;
}

ompl_shim_status copy_out(const std::string &s, char *buf, size_t buf_len, size_t *needed) {
    if (needed != nullptr) *needed = s.size() + 1;
    if (buf == nullptr || buf_len < s.size() + 1) return OMPL_SHIM_BUFFER_TOO_SMALL;
    std::memcpy(buf, s.c_str(), s.size() + 1);
    return OMPL_SHIM_OK;
}

}  // namespace

// ---- exported functions ------------------------------------------------------------------------

extern "C" {

void ompl_shim_version(int *major, int *minor, int *patch) {
    if (major) *major = OMPL_MAJOR_VERSION;
    if (minor) *minor = OMPL_MINOR_VERSION;
    if (patch) *patch = OMPL_PATCH_VERSION;
}

ompl_shim_status ompl_shim_set_log_handler(ompl_shim_log_fn fn, int level, char *msg,
                                           size_t msg_len) {
    return guard(msg, msg_len, [&] {
        require(level >= OMPL_SHIM_LOG_DEV2 && level <= OMPL_SHIM_LOG_NONE, "unknown log level");
        // The handlers live for the whole process: OMPL keeps a raw pointer to the active one.
        static std::mutex mutex;
        static std::vector<std::unique_ptr<ompl::msg::OutputHandler>> handlers;
        std::lock_guard<std::mutex> lock(mutex);
        if (fn != nullptr)
            handlers.push_back(std::make_unique<CallbackOutputHandler>(fn));
        else
            handlers.push_back(std::make_unique<SilentOutputHandler>());
        ompl::msg::useOutputHandler(handlers.back().get());
        ompl::msg::setLogLevel(static_cast<ompl::msg::LogLevel>(level));
    });
}

size_t ompl_shim_planner_count(void) {
    try {
        return registry().size();
    } catch (...) {
        return 0;
    }
}

const char *ompl_shim_planner_name(size_t index) {
    try {
        const auto &r = registry();
        return index < r.size() ? r[index].name : nullptr;
    } catch (...) {
        return nullptr;
    }
}

size_t ompl_shim_unsupported_planner_count(void) {
    return sizeof(kUnsupported) / sizeof(kUnsupported[0]);
}

const char *ompl_shim_unsupported_planner_name(size_t index) {
    return index < ompl_shim_unsupported_planner_count() ? kUnsupported[index].name : nullptr;
}

const char *ompl_shim_unsupported_planner_reason(size_t index) {
    return index < ompl_shim_unsupported_planner_count() ? kUnsupported[index].reason : nullptr;
}

}  // extern "C"

namespace {

// Builds a problem over one RealVectorStateSpace (parts empty) or a CompoundStateSpace of one
// RealVectorStateSpace per part (weight 1 each), with the flat bounds.
std::unique_ptr<ompl_shim_problem> make_problem(size_t dim, std::vector<size_t> parts,
                                                const double *lower, const double *upper,
                                                uint64_t seed) {
    require(dim > 0, "the space needs at least one dimension");
    require(lower != nullptr && upper != nullptr, "null bounds");
    for (size_t i = 0; i < dim; ++i) {
        if (!std::isfinite(lower[i]) || !std::isfinite(upper[i]) || !(lower[i] < upper[i])) {
            fail(OMPL_SHIM_BAD_ARGUMENT, "bounds of dimension " + std::to_string(i) +
                                             " are not finite with lower < upper");
        }
    }
    auto p = std::make_unique<ompl_shim_problem>();
    p->dim = dim;
    p->parts = std::move(parts);
    p->lower.assign(lower, lower + dim);
    p->upper.assign(upper, upper + dim);
    p->seeds = std::make_shared<SeedSource>(seed);
    std::shared_ptr<SeedSource> seeds = p->seeds;
    auto real_space = [&](size_t from, size_t n) {
        auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned int>(n));
        ob::RealVectorBounds bounds(static_cast<unsigned int>(n));
        for (size_t i = 0; i < n; ++i) {
            bounds.setLow(static_cast<unsigned int>(i), lower[from + i]);
            bounds.setHigh(static_cast<unsigned int>(i), upper[from + i]);
        }
        space->setBounds(bounds);
        space->setStateSamplerAllocator([seeds](const ob::StateSpace *s) -> ob::StateSamplerPtr {
            return std::make_shared<SeededSampler>(s, seeds->next());
        });
        return space;
    };
    if (p->parts.empty()) {
        p->space = real_space(0, dim);
    } else {
        auto compound = std::make_shared<ob::CompoundStateSpace>();
        size_t at = 0;
        for (size_t i = 0; i < p->parts.size(); ++i) {
            auto part = real_space(at, p->parts[i]);
            part->setName("part" + std::to_string(i));
            compound->addSubspace(part, 1.0);
            at += p->parts[i];
        }
        compound->lock();
        compound->setStateSamplerAllocator(
            [seeds](const ob::StateSpace *s) -> ob::StateSamplerPtr {
                return std::make_shared<SeededCompoundSampler>(s->as<ob::CompoundStateSpace>(),
                                                               seeds->next());
            });
        p->space = compound;
    }
    p->si = std::make_shared<ob::SpaceInformation>(p->space);
    p->pdef = std::make_shared<ob::ProblemDefinition>(p->si);
    return p;
}

}  // namespace

extern "C" {

ompl_shim_status ompl_shim_problem_new(size_t dim, const double *lower, const double *upper,
                                       uint64_t seed, ompl_shim_problem **out, char *msg,
                                       size_t msg_len) {
    return guard(msg, msg_len, [&] {
        require(out != nullptr, "null output handle");
        *out = nullptr;
        *out = make_problem(dim, {}, lower, upper, seed).release();
    });
}

ompl_shim_status ompl_shim_problem_new_compound(size_t parts, const size_t *part_dims,
                                                const double *lower, const double *upper,
                                                uint64_t seed, ompl_shim_problem **out,
                                                char *msg, size_t msg_len) {
    return guard(msg, msg_len, [&] {
        require(out != nullptr, "null output handle");
        *out = nullptr;
        require(parts > 0, "the compound space needs at least one part");
        require(part_dims != nullptr, "null part dimensions");
        size_t dim = 0;
        for (size_t i = 0; i < parts; ++i) {
            if (part_dims[i] == 0)
                fail(OMPL_SHIM_BAD_ARGUMENT, "part " + std::to_string(i) + " has no dimensions");
            dim += part_dims[i];
        }
        *out = make_problem(dim, std::vector<size_t>(part_dims, part_dims + parts), lower, upper,
                            seed)
                   .release();
    });
}

ompl_shim_status ompl_shim_problem_distance(const ompl_shim_problem *p, const double *a,
                                            const double *b, size_t dim, double *out, char *msg,
                                            size_t msg_len) {
    return guard(msg, msg_len, [&] {
        require_problem(p);
        require(out != nullptr, "null output");
        require_state(p, a, dim, "first state");
        require_state(p, b, dim, "second state");
        ob::ScopedState<> sa(p->space), sb(p->space);
        p->copy_in(sa.get(), a);
        p->copy_in(sb.get(), b);
        *out = p->space->distance(sa.get(), sb.get());
    });
}

void ompl_shim_problem_free(ompl_shim_problem *problem) {
    try {
        delete problem;
    } catch (...) {
        // A destructor that throws has nowhere to report to; swallow rather than terminate.
    }
}

ompl_shim_status ompl_shim_problem_set_state_validity(ompl_shim_problem *p,
                                                      ompl_shim_state_validity_fn fn, void *user,
                                                      char *msg, size_t msg_len) {
    return guard(msg, msg_len, [&] {
        require_problem(p);
        require(fn != nullptr, "null validity callback");
        p->validity_fn = fn;
        p->validity_user = user;
        p->si->setStateValidityChecker(std::make_shared<CallbackValidityChecker>(p->si.get(), p));
    });
}

ompl_shim_status ompl_shim_problem_set_motion_validity(ompl_shim_problem *p,
                                                       ompl_shim_motion_validity_fn fn,
                                                       void *user, char *msg, size_t msg_len) {
    return guard(msg, msg_len, [&] {
        require_problem(p);
        p->motion_fn = fn;
        p->motion_user = user;
        if (fn != nullptr)
            p->si->setMotionValidator(std::make_shared<CallbackMotionValidator>(p->si.get(), p));
        else
            p->si->setMotionValidator(std::make_shared<ob::DiscreteMotionValidator>(p->si.get()));
    });
}

ompl_shim_status ompl_shim_problem_set_resolution(ompl_shim_problem *p, double fraction,
                                                  char *msg, size_t msg_len) {
    return guard(msg, msg_len, [&] {
        require_problem(p);
        require(std::isfinite(fraction), "the resolution is not finite");
        // OMPL itself rejects values outside (0, 1) with an exception, reported as such.
        p->si->setStateValidityCheckingResolution(fraction);
    });
}

ompl_shim_status ompl_shim_problem_set_start(ompl_shim_problem *p, const double *q, size_t dim,
                                             char *msg, size_t msg_len) {
    return guard(msg, msg_len, [&] {
        require_problem(p);
        require_state(p, q, dim, "start");
        ob::ScopedState<> start(p->space);
        p->copy_in(start.get(), q);
        p->pdef->clearStartStates();
        p->pdef->addStartState(start);
        p->has_start = true;
    });
}

ompl_shim_status ompl_shim_problem_set_goal_states(ompl_shim_problem *p, const double *q,
                                                   size_t count, size_t dim, double threshold,
                                                   char *msg, size_t msg_len) {
    return guard(msg, msg_len, [&] {
        require_problem(p);
        require(count > 0, "no goal state");
        require(std::isfinite(threshold) && threshold >= 0.0,
                "the goal threshold must be finite and >= 0");
        for (size_t k = 0; k < count; ++k) require_state(p, q + k * dim, dim, "goal");
        auto to_state = [&](size_t k) {
            ob::ScopedState<> g(p->space);
            p->copy_in(g.get(), q + k * dim);
            return g;
        };
        if (count == 1) {
            // A single state is an ob::GoalState: some planners (QRRT) accept nothing else.
            auto goal = std::make_shared<ob::GoalState>(p->si);
            goal->setState(to_state(0));
            goal->setThreshold(threshold);
            p->pdef->setGoal(goal);
        } else {
            auto goal = std::make_shared<ob::GoalStates>(p->si);
            for (size_t k = 0; k < count; ++k) goal->addState(to_state(k));
            goal->setThreshold(threshold);
            p->pdef->setGoal(goal);
        }
        p->goal_fn = nullptr;
        p->has_goal = true;
    });
}

ompl_shim_status ompl_shim_problem_set_goal_region(ompl_shim_problem *p,
                                                   ompl_shim_goal_distance_fn fn, void *user,
                                                   double threshold, char *msg, size_t msg_len) {
    return guard(msg, msg_len, [&] {
        require_problem(p);
        require(fn != nullptr, "null goal distance callback");
        require(std::isfinite(threshold) && threshold >= 0.0,
                "the goal threshold must be finite and >= 0");
        p->goal_fn = fn;
        p->goal_user = user;
        auto goal = std::make_shared<CallbackGoalRegion>(p->si, p);
        goal->setThreshold(threshold);
        p->pdef->setGoal(goal);
        p->has_goal = true;
    });
}

ompl_shim_status ompl_shim_problem_set_path_length_objective(ompl_shim_problem *p,
                                                             double cost_threshold, char *msg,
                                                             size_t msg_len) {
    return guard(msg, msg_len, [&] {
        require_problem(p);
        auto obj = std::make_shared<SeededPathLength>(p->si, p->seeds);
        if (std::isfinite(cost_threshold) && cost_threshold > 0.0)
            obj->setCostThreshold(ob::Cost(cost_threshold));
        p->pdef->setOptimizationObjective(obj);
        p->objective_set = true;
    });
}

ompl_shim_status ompl_shim_problem_set_planner(ompl_shim_problem *p, const char *name, char *msg,
                                               size_t msg_len) {
    return guard(msg, msg_len, [&] {
        require_problem(p);
        require(name != nullptr, "null planner name");
        for (const auto &entry : registry()) {
            if (std::strcmp(entry.name, name) == 0) {
                p->planner = entry.make(p->si, *p->seeds);
                p->planner_name = entry.name;
                return;
            }
        }
        fail(OMPL_SHIM_UNKNOWN_PLANNER, std::string("unknown planner '") + name + "'");
    });
}

ompl_shim_status ompl_shim_problem_params(const ompl_shim_problem *p, char *buf, size_t buf_len,
                                          size_t *needed, char *msg, size_t msg_len) {
    ompl_shim_status copied = OMPL_SHIM_OK;
    ompl_shim_status st = guard(msg, msg_len, [&] {
        require_problem(p);
        require_planner(p);
        copied = copy_out(param_records(p->planner->params()), buf, buf_len, needed);
    });
    if (st == OMPL_SHIM_OK && copied != OMPL_SHIM_OK) write_msg(msg, msg_len, "buffer too small");
    return st != OMPL_SHIM_OK ? st : copied;
}

ompl_shim_status ompl_shim_problem_set_param(ompl_shim_problem *p, const char *key,
                                             const char *value, char *msg, size_t msg_len) {
    return guard(msg, msg_len, [&] {
        require_problem(p);
        require_planner(p);
        require(key != nullptr && value != nullptr, "null parameter key or value");
        ob::ParamSet &params = p->planner->params();
        if (!params.hasParam(key)) {
            fail(OMPL_SHIM_UNKNOWN_PARAM, std::string("planner ") + p->planner_name +
                                              " has no parameter '" + key + "'");
        }
        // setParam returns false when boost::lexical_cast cannot parse the value; setters that
        // reject a parsed value throw ompl::Exception, which guard() reports.
        // OMPL's own conversions throw std::invalid_argument (caught by OMPL, setParam returns
        // false) or other exceptions (not caught) depending on the type, so check the text
        // against the parameter's type first; what remains thrown is a setter rejecting a
        // well-formed value, which guard() reports as an exception.
        bool parsed = parses_as(param_kind(params.getParams().at(key)), value) &&
                      params.setParam(key, value);
        if (!parsed) {
            fail(OMPL_SHIM_BAD_PARAM_VALUE, std::string("planner ") + p->planner_name +
                                                " cannot parse '" + value + "' for parameter '" +
                                                key + "'");
        }
    });
}

ompl_shim_status ompl_shim_problem_get_param(const ompl_shim_problem *p, const char *key,
                                             char *buf, size_t buf_len, size_t *needed, char *msg,
                                             size_t msg_len) {
    ompl_shim_status copied = OMPL_SHIM_OK;
    ompl_shim_status st = guard(msg, msg_len, [&] {
        require_problem(p);
        require_planner(p);
        require(key != nullptr, "null parameter key");
        std::string value;
        if (!p->planner->params().getParam(key, value)) {
            fail(OMPL_SHIM_UNKNOWN_PARAM, std::string("planner ") + p->planner_name +
                                              " has no parameter '" + key + "'");
        }
        copied = copy_out(value, buf, buf_len, needed);
    });
    if (st == OMPL_SHIM_OK && copied != OMPL_SHIM_OK) write_msg(msg, msg_len, "buffer too small");
    return st != OMPL_SHIM_OK ? st : copied;
}

ompl_shim_status ompl_shim_problem_solve(ompl_shim_problem *p,
                                         const ompl_shim_solve_options *options,
                                         ompl_shim_solve_result *result, char *msg,
                                         size_t msg_len) {
    return guard(msg, msg_len, [&] {
        require_problem(p);
        require(options != nullptr && result != nullptr, "null options or result");
        require(std::isfinite(options->time_limit) && options->time_limit > 0.0,
                "the time limit must be finite and > 0");
        require_planner(p);
        if (!p->has_start) fail(OMPL_SHIM_NOT_READY, "no start state has been set");
        if (!p->has_goal) fail(OMPL_SHIM_NOT_READY, "no goal has been set");
        *result = ompl_shim_solve_result{};
        result->distance_to_goal = std::numeric_limits<double>::quiet_NaN();
        p->path.reset();
        p->aborted.store(false);
        // QRRT (MultiQuotient::setProblemDefinition) dereferences the goal as an ob::GoalState
        // without checking: any other goal would crash inside OMPL.
        if (p->planner_name == "QRRT" &&
            dynamic_cast<ob::GoalState *>(p->pdef->getGoal().get()) == nullptr) {
            result->planner_status = OMPL_SHIM_PLANNER_UNRECOGNIZED_GOAL_TYPE;
            return;
        }

        // The projection first: the space's setup would otherwise register and set up OMPL's
        // own (unseeded, sampled) default projection.
        install_seeded_projection(p);
        if (!p->si->isSetup()) p->si->setup();
        // Optimising planners without an objective would allocate their own path-length
        // objective (and with it, for informed planners, an unseeded informed sampler). Give
        // them the seeded one with the threshold OMPL's own default has: zero (use the whole
        // budget), except PRM and LazyPRM, which default to "the first solution is enough".
        if (!p->objective_set && p->planner->getSpecs().optimizingPaths) {
            auto obj = std::make_shared<SeededPathLength>(p->si, p->seeds);
            if (p->planner_name == "PRM" || p->planner_name == "LazyPRM")
                obj->setCostThreshold(obj->infiniteCost());
            p->pdef->setOptimizationObjective(obj);
            p->objective_set = true;
        }
        // "Stop at the first exact solution": optimising planners only report their solution
        // when they stop, so also make any solution satisfy the objective for this solve.
        std::unique_ptr<ThresholdRestore> restore;
        if (options->stop_at_exact_solution && p->pdef->hasOptimizationObjective())
            restore = std::make_unique<ThresholdRestore>(p->pdef->getOptimizationObjective());
        // Only a planner that has been set up holds data (AITstar::clear() crashes before setup).
        if (options->clear_before_solve && p->planner->isSetup()) p->planner->clear();
        p->planner->setProblemDefinition(p->pdef);
        if (!p->planner->isSetup()) p->planner->setup();

        ob::PlannerTerminationCondition ptc =
            ob::timedPlannerTerminationCondition(options->time_limit);
        ompl_shim_problem *self = p;
        ptc = ob::plannerOrTerminationCondition(
            ptc, ob::PlannerTerminationCondition([self] { return self->aborted.load(); }));
        if (options->stop_at_exact_solution)
            ptc = ob::plannerOrTerminationCondition(
                ptc, ob::exactSolnPlannerTerminationCondition(p->pdef));
        std::unique_ptr<ob::IterationTerminationCondition> iterations;
        if (options->max_iterations > 0) {
            iterations = std::make_unique<ob::IterationTerminationCondition>(options->max_iterations);
            ptc = ob::plannerOrTerminationCondition(ptc, *iterations);
        }
        std::unique_ptr<ob::CostConvergenceTerminationCondition> convergence;
        if (options->convergence_window > 0) {
            require(std::isfinite(options->convergence_epsilon) && options->convergence_epsilon > 0,
                    "the convergence epsilon must be finite and > 0");
            convergence = std::make_unique<ob::CostConvergenceTerminationCondition>(
                p->pdef, options->convergence_window, options->convergence_epsilon);
            ptc = ob::plannerOrTerminationCondition(ptc, *convergence);
        }

        ompl::time::point start = ompl::time::now();
        ob::PlannerStatus status = p->planner->solve(ptc);
        result->planning_time = ompl::time::seconds(ompl::time::now() - start);
        result->planner_status = static_cast<int>(status.operator ob::PlannerStatus::StatusType());
        result->aborted_by_callback = p->aborted.load() ? 1 : 0;

        if (p->pdef->hasSolution()) {
            auto solution = p->pdef->getSolutionPath();
            auto geometric = std::dynamic_pointer_cast<og::PathGeometric>(solution);
            if (geometric) {
                p->path = std::make_unique<og::PathGeometric>(*geometric);
                result->path_states = p->path->getStateCount();
                if (result->path_states > 0) {
                    double d = std::numeric_limits<double>::quiet_NaN();
                    p->pdef->getGoal()->isSatisfied(p->path->getStates().back(), &d);
                    result->distance_to_goal = d;
                }
            }
        }
        p->pdef->clearSolutionPaths();
    });
}

ompl_shim_status ompl_shim_problem_simplify(ompl_shim_problem *p, double max_time,
                                            size_t *path_states, char *msg, size_t msg_len) {
    return guard(msg, msg_len, [&] {
        require_problem(p);
        require(std::isfinite(max_time) && max_time > 0.0, "the simplification time must be > 0");
        if (!p->path) fail(OMPL_SHIM_NOT_READY, "there is no solution path to simplify");
        SeededSimplifier simplifier(p->si, p->pdef->getGoal(), p->seeds->next());
        simplifier.simplify(*p->path, max_time);
        if (path_states) *path_states = p->path->getStateCount();
    });
}

ompl_shim_status ompl_shim_problem_interpolate(ompl_shim_problem *p, size_t count,
                                               size_t *path_states, char *msg, size_t msg_len) {
    return guard(msg, msg_len, [&] {
        require_problem(p);
        if (!p->path) fail(OMPL_SHIM_NOT_READY, "there is no solution path to interpolate");
        if (count == 0)
            p->path->interpolate();
        else
            p->path->interpolate(static_cast<unsigned int>(count));
        if (path_states) *path_states = p->path->getStateCount();
    });
}

ompl_shim_status ompl_shim_problem_path(const ompl_shim_problem *p, double *out, size_t capacity,
                                        size_t *path_states, char *msg, size_t msg_len) {
    return guard(msg, msg_len, [&] {
        require_problem(p);
        if (!p->path) fail(OMPL_SHIM_NOT_READY, "there is no solution path");
        size_t n = p->path->getStateCount();
        if (path_states) *path_states = n;
        if (capacity < n * p->dim) fail(OMPL_SHIM_BUFFER_TOO_SMALL, "path buffer too small");
        require(out != nullptr || n == 0, "null output buffer");
        for (size_t k = 0; k < n; ++k)
            p->copy_out(p->path->getState(static_cast<unsigned int>(k)), out + k * p->dim);
    });
}

ompl_shim_status ompl_shim_selftest_throw(int kind, char *msg, size_t msg_len) {
    return guard(msg, msg_len, [&] {
        switch (kind) {
            case OMPL_SHIM_THROW_OMPL:
                throw ompl::Exception("selftest", "ompl::Exception");
            case OMPL_SHIM_THROW_STD:
                throw std::runtime_error("selftest: std::runtime_error");
            case OMPL_SHIM_THROW_OTHER:
                throw 42;
            default:
                fail(OMPL_SHIM_BAD_ARGUMENT, "unknown selftest kind " + std::to_string(kind));
        }
    });
}

}  // extern "C"
