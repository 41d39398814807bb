/*
 * Relay's C ABI over the system OMPL (1.5.x), geometric planning in a RealVectorStateSpace or a
 * CompoundStateSpace of RealVectorStateSpaces.
 *
 * Rules (see DESIGN.md, "FFI rules"):
 *  - every handle is opaque and freed by its *_free function;
 *  - no C++ exception crosses this boundary: every function returns an ompl_shim_status and, on
 *    failure, writes a NUL-terminated message into the caller's buffer (msg, msg_len), truncated
 *    to fit;
 *  - callbacks into the caller never throw (the Rust side catches panics and reports them
 *    through the return value).
 *
 * The exception barrier and what it cannot reach:
 *  - every fallible function runs its body inside one try/catch (the shim's `guard`): an
 *    ompl::Exception becomes OMPL_SHIM_EXCEPTION with "OMPL exception: <what>", any other
 *    std::exception OMPL_SHIM_EXCEPTION with "C++ exception: <what>", anything else
 *    (`throw 42`) OMPL_SHIM_UNKNOWN_EXCEPTION; ompl_shim_selftest_throw exercises each branch.
 *  - The barrier only covers the calling thread. Some planners run work on threads OMPL starts
 *    itself: AnytimePathShortening, CForest, pRRT and pSBL plan on std::threads, and PRM,
 *    PRMstar, SPARS and SPARStwo check for solutions on a second std::thread during solve. A C++
 *    exception thrown on such a thread never reaches the guard: it leaves the thread's function
 *    and std::terminate aborts the process. Nothing on the C side can catch it.
 *  - How Relay keeps those threads from throwing: the callbacks they call (state validity,
 *    motion validity, goal distance, log) are Rust `extern "C"` trampolines (motion/src/ffi.rs)
 *    that run the closure under catch_unwind and report a panic as a return value (-1 = abort,
 *    NaN goal distance), so no callback throws or unwinds into OMPL; the shim's adapters
 *    around them only copy state values (allocating only for compound states of more than 128
 *    values, once per thread), interpolate with OMPL's own state space and compare; and the one
 *    OMPL throw known to happen on a planner's thread (PathLengthDirectInfSampler on a
 *    CompoundStateSpace, in informed planners) is avoided by handing compound spaces a
 *    RejectionInfSampler. What remains is an allocation failure (std::bad_alloc) or an OMPL bug
 *    on such a thread, which aborts the process.
 *
 * bindgen runs over this header only; it must stay plain C.
 */
#ifndef RELAY_OMPL_SHIM_H
#define RELAY_OMPL_SHIM_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- status codes returned by every fallible function ---------------------------------- */
typedef int ompl_shim_status;
#define OMPL_SHIM_OK 0
#define OMPL_SHIM_BAD_ARGUMENT 1      /* a null pointer, a wrong dimension, a non-finite value  */
#define OMPL_SHIM_UNKNOWN_PLANNER 2   /* the planner name is not one this shim can construct    */
#define OMPL_SHIM_UNKNOWN_PARAM 3     /* the planner has no parameter of that name (hasParam)   */
#define OMPL_SHIM_BAD_PARAM_VALUE 4   /* OMPL could not parse the value (setParam == false)     */
#define OMPL_SHIM_NOT_READY 5         /* e.g. solve before a planner or a start was set         */
#define OMPL_SHIM_BUFFER_TOO_SMALL 6  /* the output buffer is too small; *needed says how big  */
#define OMPL_SHIM_EXCEPTION 7         /* a std::exception (ompl::Exception included) was thrown */
#define OMPL_SHIM_UNKNOWN_EXCEPTION 8 /* something that is not a std::exception was thrown      */

/* ---- kinds for ompl_shim_selftest_throw -------------------------------------------------- */
#define OMPL_SHIM_THROW_OMPL 0  /* an ompl::Exception (a std::runtime_error subclass)           */
#define OMPL_SHIM_THROW_STD 1   /* a std::runtime_error, not an ompl::Exception                 */
#define OMPL_SHIM_THROW_OTHER 2 /* an int (`throw 42`): not a std::exception at all             */

/* ---- solve outcome: the values of ompl::base::PlannerStatus::StatusType (checked by the shim) */
#define OMPL_SHIM_PLANNER_UNKNOWN 0
#define OMPL_SHIM_PLANNER_INVALID_START 1
#define OMPL_SHIM_PLANNER_INVALID_GOAL 2
#define OMPL_SHIM_PLANNER_UNRECOGNIZED_GOAL_TYPE 3
#define OMPL_SHIM_PLANNER_TIMEOUT 4
#define OMPL_SHIM_PLANNER_APPROXIMATE_SOLUTION 5
#define OMPL_SHIM_PLANNER_EXACT_SOLUTION 6
#define OMPL_SHIM_PLANNER_CRASH 7
#define OMPL_SHIM_PLANNER_ABORT 8

/* ---- log levels: the values of ompl::msg::LogLevel ------------------------------------- */
#define OMPL_SHIM_LOG_DEV2 (-2)
#define OMPL_SHIM_LOG_DEV1 (-1)
#define OMPL_SHIM_LOG_DEBUG 0
#define OMPL_SHIM_LOG_INFO 1
#define OMPL_SHIM_LOG_WARN 2
#define OMPL_SHIM_LOG_ERROR 3
#define OMPL_SHIM_LOG_NONE 4

/* ---- callbacks ------------------------------------------------------------------------- */

/* State validity: 1 = valid, 0 = invalid, negative = abort the current solve (the callback
 * failed; the caller keeps the reason). May be called from several threads at once by OMPL's
 * parallel planners. */
typedef int (*ompl_shim_state_validity_fn)(void *user, const double *q, size_t dim);

/* Motion validity of the straight segment a -> b, checked in one call: 1 = valid, 0 = invalid,
 * negative = abort. When invalid and last_valid is not null, the callee writes the fraction in
 * [0, 1) of the segment up to which it is known to be valid. */
typedef int (*ompl_shim_motion_validity_fn)(void *user, const double *a, const double *b,
                                            size_t dim, double *last_valid);

/* Distance from q to a goal region; NaN aborts the current solve. */
typedef double (*ompl_shim_goal_distance_fn)(void *user, const double *q, size_t dim);

/* Receives OMPL's log messages (level is one of OMPL_SHIM_LOG_*). Must not throw. */
typedef void (*ompl_shim_log_fn)(int level, const char *text, const char *file, int line);

/* ---- library ---------------------------------------------------------------------------- */

/* OMPL's version from its major/minor/patch macros (Debian's OMPL_VERSION string is empty). */
void ompl_shim_version(int *major, int *minor, int *patch);

/* Routes OMPL's console output to `fn` (or silences it when fn is null) and sets the level. */
ompl_shim_status ompl_shim_set_log_handler(ompl_shim_log_fn fn, int level, char *msg,
                                           size_t msg_len);

/* The planners this shim can construct, by OMPL class name ("RRTConnect", ...). The strings
 * have static storage duration. */
size_t ompl_shim_planner_count(void);
const char *ompl_shim_planner_name(size_t index);

/* Planners of OMPL's geometric namespace that exist but need more than a SpaceInformation
 * (an experience database, a vector field, a task space, a decomposition), with the reason. */
size_t ompl_shim_unsupported_planner_count(void);
const char *ompl_shim_unsupported_planner_name(size_t index);
const char *ompl_shim_unsupported_planner_reason(size_t index);

/* ---- a planning problem: space + space information + problem definition + planner ------- */
typedef struct ompl_shim_problem ompl_shim_problem;

/* A RealVectorStateSpace of `dim` dimensions with per-dimension bounds. `seed` seeds every
 * random number generator this problem's planner, samplers and simplifier use. */
ompl_shim_status ompl_shim_problem_new(size_t dim, const double *lower, const double *upper,
                                       uint64_t seed, ompl_shim_problem **out, char *msg,
                                       size_t msg_len);
/* A CompoundStateSpace of `parts` RealVectorStateSpaces (weight 1 each), part i of
 * part_dims[i] dimensions, with the bounds of all parts flat in `lower`/`upper` (part 0's
 * first). Every state this problem takes or gives (callbacks, start, goals, path, distance)
 * is flat too: all parts' values in order, sum(part_dims) of them. The space's distance is
 * OMPL's compound one, the sum of the parts' Euclidean distances. */
ompl_shim_status ompl_shim_problem_new_compound(size_t parts, const size_t *part_dims,
                                                const double *lower, const double *upper,
                                                uint64_t seed, ompl_shim_problem **out,
                                                char *msg, size_t msg_len);
void ompl_shim_problem_free(ompl_shim_problem *problem);

/* The space's distance (StateSpace::distance) between two flat states of `dim` values. */
ompl_shim_status ompl_shim_problem_distance(const ompl_shim_problem *problem, const double *a,
                                            const double *b, size_t dim, double *out,
                                            char *msg, size_t msg_len);

ompl_shim_status ompl_shim_problem_set_state_validity(ompl_shim_problem *problem,
                                                      ompl_shim_state_validity_fn fn, void *user,
                                                      char *msg, size_t msg_len);

/* fn == NULL restores OMPL's DiscreteMotionValidator (the default). */
ompl_shim_status ompl_shim_problem_set_motion_validity(ompl_shim_problem *problem,
                                                       ompl_shim_motion_validity_fn fn,
                                                       void *user, char *msg, size_t msg_len);

/* SpaceInformation::setStateValidityCheckingResolution: a fraction of the space's extent. */
ompl_shim_status ompl_shim_problem_set_resolution(ompl_shim_problem *problem, double fraction,
                                                  char *msg, size_t msg_len);

ompl_shim_status ompl_shim_problem_set_start(ompl_shim_problem *problem, const double *q,
                                             size_t dim, char *msg, size_t msg_len);

/* Replaces the goal by a set of goal states (ompl::base::GoalStates) reached within
 * `threshold` (distance in the space). `q` holds `count` states of `dim` values each. */
ompl_shim_status ompl_shim_problem_set_goal_states(ompl_shim_problem *problem, const double *q,
                                                   size_t count, size_t dim, double threshold,
                                                   char *msg, size_t msg_len);

/* Replaces the goal by a region given by a distance function (ompl::base::GoalRegion). Not
 * sampleable: bidirectional planners report an unrecognised goal type. */
ompl_shim_status ompl_shim_problem_set_goal_region(ompl_shim_problem *problem,
                                                   ompl_shim_goal_distance_fn fn, void *user,
                                                   double threshold, char *msg, size_t msg_len);

/* Path-length optimisation objective; cost_threshold <= 0 or NaN: none (optimising planners
 * then use their whole time budget). */
ompl_shim_status ompl_shim_problem_set_path_length_objective(ompl_shim_problem *problem,
                                                             double cost_threshold, char *msg,
                                                             size_t msg_len);

/* Allocates the named planner (replacing any previous one). */
ompl_shim_status ompl_shim_problem_set_planner(ompl_shim_problem *problem, const char *name,
                                               char *msg, size_t msg_len);

/* The planner's parameters as records "name\x1fvalue\x1frange_suggestion\x1e", in ParamSet
 * order. If buf_len is too small, returns OMPL_SHIM_BUFFER_TOO_SMALL and sets *needed. */
ompl_shim_status ompl_shim_problem_params(const ompl_shim_problem *problem, char *buf,
                                          size_t buf_len, size_t *needed, char *msg,
                                          size_t msg_len);

/* ParamSet::setParam after hasParam: OMPL_SHIM_UNKNOWN_PARAM / OMPL_SHIM_BAD_PARAM_VALUE. */
ompl_shim_status ompl_shim_problem_set_param(ompl_shim_problem *problem, const char *key,
                                             const char *value, char *msg, size_t msg_len);

/* ParamSet::getParam into buf (NUL-terminated). */
ompl_shim_status ompl_shim_problem_get_param(const ompl_shim_problem *problem, const char *key,
                                             char *buf, size_t buf_len, size_t *needed,
                                             char *msg, size_t msg_len);

typedef struct ompl_shim_solve_options {
    double time_limit;             /* seconds, > 0                                              */
    int stop_at_exact_solution;    /* also stop at the first exact solution (optimising planners) */
    uint32_t max_iterations;       /* 0: no limit; else IterationTerminationCondition           */
    uint32_t convergence_window;   /* 0: off; else CostConvergenceTerminationCondition          */
    double convergence_epsilon;    /* its relative cost improvement threshold                   */
    int clear_before_solve;        /* Planner::clear() first (drops a multi-query roadmap)      */
} ompl_shim_solve_options;

typedef struct ompl_shim_solve_result {
    int planner_status;            /* OMPL_SHIM_PLANNER_*                                       */
    int aborted_by_callback;       /* a callback returned a negative value / NaN                */
    double distance_to_goal;       /* of the solution path's end, when there is a path           */
    double planning_time;          /* seconds spent in Planner::solve                           */
    size_t path_states;            /* states in the stored solution path (0: none)              */
} ompl_shim_solve_result;

ompl_shim_status ompl_shim_problem_solve(ompl_shim_problem *problem,
                                         const ompl_shim_solve_options *options,
                                         ompl_shim_solve_result *result, char *msg,
                                         size_t msg_len);

/* PathSimplifier::simplify on the stored solution path, within max_time seconds. */
ompl_shim_status ompl_shim_problem_simplify(ompl_shim_problem *problem, double max_time,
                                            size_t *path_states, char *msg, size_t msg_len);

/* PathGeometric::interpolate(count) on the stored path; count == 0: OMPL's default
 * (by the state validity checking resolution). */
ompl_shim_status ompl_shim_problem_interpolate(ompl_shim_problem *problem, size_t count,
                                               size_t *path_states, char *msg, size_t msg_len);

/* Copies the stored path (path_states x dim values, row-major) into out. */
ompl_shim_status ompl_shim_problem_path(const ompl_shim_problem *problem, double *out,
                                        size_t capacity, size_t *path_states, char *msg,
                                        size_t msg_len);

/* ---- test hook ---------------------------------------------------------------------------- */

/* Test hook for the exception barrier: throws the C++ exception named by `kind`
 * (OMPL_SHIM_THROW_*) inside the same guard every other function uses, and returns what the
 * guard made of it (a status and the message in msg). An unknown kind is OMPL_SHIM_BAD_ARGUMENT. */
ompl_shim_status ompl_shim_selftest_throw(int kind, char *msg, size_t msg_len);

#ifdef __cplusplus
}
#endif

#endif /* RELAY_OMPL_SHIM_H */
