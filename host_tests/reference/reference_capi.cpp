// C ABI of the double reference for Python (ctypes). Compiled once per plant with the
// model header of harness/independent.py:
//   -DMPTSC_MODEL_HEADER='"independent_model.hpp"' -DMPTSC_MODEL=independent::Model
// Every input-shaped argument is nu doubles (one input: one double behind the pointer);
// the run-time parameters are npar doubles. Functions that score or step the model use
// the run-time parameters of the handle they are given.
#include <chrono>
#include <cstdint>
#include <vector>

#include MPTSC_MODEL_HEADER
#include "mptsc_reference.hpp"

using M = MPTSC_MODEL;
using Ref = mptsc_ref::Mptsc<M>;
using State = M::State;
using Input = M::Input;

namespace {
State load(const double *p)
{
    return Eigen::Map<const State>(p);
}

Input load_input(const double *p)
{
    return Eigen::Map<const Input>(p);
}

Ref &ref(void *p)
{
    return *static_cast<Ref *>(p);
}

void store(const State &x, double *out)
{
    for (int i = 0; i < M::nx; ++i) out[i] = x(i);
}
}  // namespace

extern "C" {

// 0 nx, 1 nu, 2 N (the set before refinement), 3 np, 4 npar, 5 refinement rounds R,
// 6 candidates per step N + 2 nu R
int32_t ref_dims(int32_t which)
{
    switch (which) {
    case 0: return M::nx;
    case 1: return M::nu;
    case 2: return M::ncand;
    case 3: return M::np;
    case 4: return M::npar;
    case 5: return M::refine;
    case 6: return Ref::kTotal;
    default: return -1;
    }
}

void *ref_new() { return new Ref(); }
void ref_free(void *p) { delete static_cast<Ref *>(p); }
void ref_reset(void *p) { ref(p).reset(); }
void ref_set_u_prev(void *p, const double *u) { ref(p).set_u_prev(load_input(u)); }
void ref_u_prev(void *p, double *out)
{
    for (int j = 0; j < M::nu; ++j) out[j] = ref(p).u_prev()(j);
}
void ref_set_alpha(void *p, const double *a) { ref(p).set_alpha(load_input(a)); }
void ref_alpha(void *p, double *out)
{
    for (int j = 0; j < M::nu; ++j) out[j] = ref(p).alpha()(j);
}
int32_t ref_index(void *p) { return ref(p).index(); }
double ref_cost(void *p) { return ref(p).cost(); }
double ref_violation(void *p) { return ref(p).violation(); }

// 0 (MPTSC_OK): accepted; 2 (MPTSC_BAD_INPUT): a value non-finite or out of its range,
// nothing changed.
int32_t ref_set_params(void *p, const double *values) { return ref(p).set_params(values) ? 0 : 2; }
void ref_params(void *p, double *out)
{
    for (int k = 0; k < M::npar; ++k) out[k] = ref(p).params()[static_cast<size_t>(k)];
}

void ref_set_estimator(void *p, int32_t nd, const double *gain, const double *lo, const double *hi)
{
    ref(p).set_estimator(nd, gain, lo, hi);
}
int32_t ref_x_pred(void *p, double *out)
{
    store(ref(p).x_pred(), out);
    return ref(p).predicted() ? 1 : 0;
}
void ref_set_x_pred(void *p, const double *x) { ref(p).set_x_pred(load(x)); }

int32_t ref_step(void *p, const double *x, const double *r, double *u)
{
    return ref(p).step(load(x), load(r), u);
}

// As ref_step, plus the duration of the step alone in ns (steady_clock).
int32_t ref_step_timed(void *p, const double *x, const double *r, double *u, double *ns)
{
    const State xs = load(x);
    const State rs = load(r);
    const auto t0 = std::chrono::steady_clock::now();
    const int32_t st = ref(p).step(xs, rs, u);
    *ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
    return st;
}

// Input j's 1-D grid for (u_prev_j, alpha_j) with n points, linear (0) or adaptive (1).
void ref_grid(int32_t j, double u_prev, double alpha, int32_t n, int32_t adaptive, double *out)
{
    const std::vector<double> c = Ref::grid(j, u_prev, alpha, n, adaptive != 0);
    for (int32_t i = 0; i < n; ++i) out[i] = c[static_cast<size_t>(i)];
}

// The set before refinement for (u_prev, alpha): N rows of nu values.
void ref_candidates(const double *u_prev, const double *alpha, double *out)
{
    const std::vector<Input> c = Ref::candidates(load_input(u_prev), load_input(alpha));
    for (size_t i = 0; i < c.size(); ++i) {
        for (int j = 0; j < M::nu; ++j) out[i * M::nu + static_cast<size_t>(j)] = c[i](j);
    }
}

// Score one input from state x (u_prev for the move cost): J, V and whether both (and
// every predicted state) are finite.
void ref_evaluate(void *p, const double *x, const double *r, const double *u, const double *u_prev, double *cost,
                  double *violation, int32_t *finite)
{
    const mptsc_ref::Evaluation<M> ev =
        Ref::evaluate(load(x), load_input(u), load_input(u_prev), load(r), ref(p).params());
    *cost = ev.cost;
    *violation = ev.violation;
    *finite = ev.finite ? 1 : 0;
}

// Predicted trajectory of one input: (np + 1) x nx values, x_0 first.
void ref_trajectory(void *p, const double *x, const double *r, const double *u, double *out)
{
    std::vector<State> traj;
    const Input uu = load_input(u);
    Ref::evaluate(load(x), uu, uu, load(r), ref(p).params(), &traj);
    for (size_t l = 0; l < traj.size(); ++l) store(traj[l], out + l * M::nx);
}

// The plant of the simulations: one sample of the prediction model's own integrator,
// zero model mismatch (Sec. III), under the handle's run-time parameters.
void ref_plant_step(void *p, const double *x, const double *u, double *out)
{
    store(mptsc_int::step<M>(load(x), load_input(u), ref(p).params()), out);
}

void ref_f(void *p, const double *x, const double *u, double *out)
{
    store(M::f(load(x), load_input(u), ref(p).params()), out);
}

// Exact Jacobians of the model: df/dx (row-major nx x nx) and df/du (row-major nx x nu).
void ref_jacobians(void *p, const double *x, const double *u, double *dfdx, double *dfdu)
{
    const M::Jacobian a = M::dfdx(load(x), load_input(u), ref(p).params());
    const M::InputJacobian b = M::dfdu(load(x), load_input(u), ref(p).params());
    for (int i = 0; i < M::nx; ++i) {
        for (int j = 0; j < M::nx; ++j) dfdx[i * M::nx + j] = a(i, j);
        for (int j = 0; j < M::nu; ++j) dfdu[i * M::nu + j] = b(i, j);
    }
}

// Open-loop decisions for n rows (x, r, u_prev[, p]), each from a fresh reference with the
// row's run-time parameters (P: n x npar, or null for those of handle p). A row whose
// parameters are refused gets MPTSC_BAD_INPUT and the safe input.
void ref_batch(void *p, int32_t n, const double *X, const double *R, const double *UP, const double *P, double *U,
               int32_t *index, int32_t *status, double *cost, double *violation)
{
    for (int32_t k = 0; k < n; ++k) {
        Ref row;
        row.set_u_prev(load_input(UP + k * M::nu));
        const bool ok = P ? row.set_params(P + k * M::npar) : row.set_params(ref(p).params().data());
        if (!ok) {
            for (int j = 0; j < M::nu; ++j) U[k * M::nu + j] = M::u_safe[static_cast<size_t>(j)];
            status[k] = mptsc_ref::kBadInput;
            index[k] = -1;
            cost[k] = 0.0;
            violation[k] = 0.0;
            continue;
        }
        status[k] = row.step(load(X + k * M::nx), load(R + k * M::nx), U + k * M::nu);
        index[k] = row.index();
        cost[k] = row.cost();
        violation[k] = row.violation();
    }
}

// Score many (x, r, u, u_prev) rows under handle p's run-time parameters: J, V, finite.
void ref_evaluate_batch(void *p, int32_t n, const double *X, const double *R, const double *Uin, const double *UP,
                        double *cost, double *violation, int32_t *finite)
{
    for (int32_t k = 0; k < n; ++k) {
        ref_evaluate(p, X + k * M::nx, R + k * M::nx, Uin + k * M::nu, UP + k * M::nu, cost + k, violation + k,
                     finite + k);
    }
}

}  // extern "C"
