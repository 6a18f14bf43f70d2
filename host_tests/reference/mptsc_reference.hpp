// Double-precision MPTSC, a second implementation of the algorithm, written from the paper
// (Sec. II, eqs. 1-8) and docs/design.md, Algorithm; generic over a model class with the
// interface of harness/independent.py's header. It shares no code with the C templates:
// candidates are computed from the mapping itself (not from a table), the rollout steps
// the unmodified continuous model f through integrators.hpp, and costs are summed exactly
// as eq. 8 reads. The model comes from the references' own front end, not the
// generator's, so a bug in the generator's parser, folding, naming or printer shows up
// as a mismatch (docs/design.md, The double reference).
//
// It implements the semantics ahead of the generator: several inputs combined into a
// product or star set, refinement rounds, the move cost (u_prev reaches the stage cost),
// per-state soft constraints and run-time parameters (docs/design.md, Candidate set to
// Run-time parameters). With one input and none of these it decides bit for bit as the
// one-input reference did: the same arithmetic in the same order.
#ifndef MPTSC_REFERENCE_HPP_
#define MPTSC_REFERENCE_HPP_

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "integrators.hpp"

namespace mptsc_ref {

enum Status { kOk = 0, kInfeasible = 1, kBadInput = 2, kDiverged = 3 };

template <class M>
struct Evaluation {
    double cost = 0.0;       // J = dt * sum stage + terminal + the soft states' weight * V
    double violation = 0.0;  // the reported V: V_hard, or the total V when every constrained state is soft
    double hard = 0.0;       // V_hard, the violation of the hard states: feasible iff 0
    bool finite = true;
};

// N of the set before refinement, from the grids alone (checked against the header's).
template <class M>
constexpr int set_size()
{
    if (M::nu == 1) return M::count[0];
    int n = 1;
    for (int j = 0; j < M::nu; ++j) {
        const int nj = M::count[static_cast<size_t>(j)];
        if (M::star) {
            n += nj - ((M::adaptive[static_cast<size_t>(j)] && nj % 2 == 1) ? 1 : 0);
        } else {
            n *= nj;
        }
    }
    return n;
}

template <class M>
class Mptsc {
public:
    using State = typename M::State;
    using Input = typename M::Input;
    using Params = typename M::Params;

    static_assert(set_size<M>() == M::ncand, "the front end and the reference count the candidate set alike");
    static constexpr int kTotal = M::ncand + 2 * M::nu * M::refine;   // candidates per step

    Mptsc() { reset(); }

    void reset()
    {
        for (int j = 0; j < M::nu; ++j) {
            u_prev_(j) = M::u_initial[static_cast<size_t>(j)];
            alpha_(j) = M::slope[static_cast<size_t>(j)];
        }
        params_ = M::param_default;
        index_ = -1;
        cost_ = 0.0;
        violation_ = 0.0;
        predicted_ = false;
        for (int j = 0; j < nd_; ++j) params_[static_cast<size_t>(M::npar - nd_ + j)] = 0.0;
    }

    // The disturbance estimator (docs/design.md, Disturbance estimator): the estimates
    // are the last nd run-time parameters; gain is nd x nx row-major, lo/hi their box.
    void set_estimator(int nd, const double *gain, const double *lo, const double *hi)
    {
        nd_ = nd;
        gain_.assign(gain, gain + static_cast<long>(nd) * M::nx);
        d_lo_.assign(lo, lo + nd);
        d_hi_.assign(hi, hi + nd);
        reset();
    }
    bool predicted() const { return predicted_; }
    const State &x_pred() const { return x_pred_; }
    void set_x_pred(const State &x)
    {
        x_pred_ = x;
        predicted_ = true;
    }

    static double clamp(int j, double u)
    {
        const size_t k = static_cast<size_t>(j);
        return std::fmin(std::fmax(u, M::u_min[k]), M::u_max[k]);
    }

    static Input clamp(const Input &u)
    {
        Input out;
        for (int j = 0; j < M::nu; ++j) out(j) = clamp(j, u(j));
        return out;
    }

    // Paper eq. 6 with the conditions of eq. 7 on input j's box [u_min, u_max]:
    // f(-1) = u_min, f(1) = u_max, f(0) = u_prev, f'(0) = alpha.
    static double adaptive_map(int j, double s, double up, double alpha)
    {
        const size_t k = static_cast<size_t>(j);
        const double m = std::pow(std::fabs(s), M::order[k]);
        if (s >= 0.0) {
            return up + alpha * s + (M::u_max[k] - up - alpha) * m;
        }
        return up + alpha * s + (M::u_min[k] - up + alpha) * m;
    }

    // Input j's 1-D grid of n points in s order around clamp(u_prev_j) (docs/design.md,
    // Linear grid, Adaptive grid).
    static std::vector<double> grid(int j, double u_prev, double alpha, int n, bool adaptive)
    {
        const size_t k = static_cast<size_t>(j);
        std::vector<double> out(static_cast<size_t>(n));
        const double up = clamp(j, u_prev);
        for (int i = 0; i < n; ++i) {
            if (adaptive) {
                const double s = -1.0 + 2.0 * i / (n - 1);
                out[static_cast<size_t>(i)] = clamp(j, adaptive_map(j, s, up, alpha));
            } else {
                out[static_cast<size_t>(i)] = M::u_min[k] + i * (M::u_max[k] - M::u_min[k]) / (n - 1);  // eq. 5
            }
        }
        return out;
    }

    static std::vector<double> grid(int j, double u_prev, double alpha)
    {
        const size_t k = static_cast<size_t>(j);
        return grid(j, u_prev, alpha, M::count[k], M::adaptive[k]);
    }

    // The set before refinement (docs/design.md, Candidate set): product, first input
    // slowest; or star, clamp(u_prev) first, then each input's grid with the others at
    // their centre, without an odd adaptive grid's middle point (index 0 already is it).
    static std::vector<Input> candidates(const Input &u_prev, const Input &alpha)
    {
        std::vector<std::vector<double>> g(static_cast<size_t>(M::nu));
        for (int j = 0; j < M::nu; ++j) g[static_cast<size_t>(j)] = grid(j, u_prev(j), alpha(j));
        std::vector<Input> out;
        out.reserve(static_cast<size_t>(M::ncand));
        if (M::nu == 1 || !M::star) {
            std::array<int, M::nu> i{};
            for (int n = 0; n < M::ncand; ++n) {
                Input c;
                for (int j = 0; j < M::nu; ++j) c(j) = g[static_cast<size_t>(j)][static_cast<size_t>(i[static_cast<size_t>(j)])];
                out.push_back(c);
                // odometer: the last input fastest
                for (int j = M::nu - 1; j >= 0; --j) {
                    const size_t k = static_cast<size_t>(j);
                    if (++i[k] < M::count[k]) break;
                    i[k] = 0;
                }
            }
            return out;
        }
        const Input centre = clamp(u_prev);
        out.push_back(centre);
        for (int j = 0; j < M::nu; ++j) {
            const size_t k = static_cast<size_t>(j);
            const int n = M::count[k];
            for (int i = 0; i < n; ++i) {
                if (M::adaptive[k] && n % 2 == 1 && 2 * i == n - 1) continue;
                Input c = centre;
                c(j) = g[k][static_cast<size_t>(i)];
                out.push_back(c);
            }
        }
        return out;
    }

    // Predict one candidate over the horizon (input held constant) and score it (eq. 8).
    // Each penalty group's V (and V_hard, and the total V) sums the states' excesses of a
    // step first, then the steps, so one soft weight for every state gives exactly weight * V.
    static Evaluation<M> evaluate(const State &x0, const Input &u, const Input &u_prev, const State &r,
                                  const Params &p, std::vector<State> *trajectory = nullptr)
    {
        Evaluation<M> ev;
        State x = x0;
        double sum = 0.0;
        double total = 0.0;
        double hard = 0.0;
        std::array<double, M::ngroups> group{};
        bool finite_states = true;
        if (trajectory) {
            trajectory->assign(1, x0);
        }
        for (int l = 1; l <= M::np; ++l) {
            x = mptsc_int::step<M>(x, u, p);
            sum += M::stage(x, u, u_prev, r, p);
            double step_total = 0.0;
            double step_hard = 0.0;
            std::array<double, M::ngroups> step_group{};
            for (int i = 0; i < M::nx; ++i) {
                const size_t k = static_cast<size_t>(i);
                for (int side = 0; side < 2; ++side) {
                    double d = 0.0;
                    if (side == 0 && M::has_max[k] && x(i) > M::x_max[k]) {
                        d = x(i) - M::x_max[k];
                    } else if (side == 1 && M::has_min[k] && x(i) < M::x_min[k]) {
                        d = M::x_min[k] - x(i);
                    } else {
                        continue;
                    }
                    step_total += d;
                    if (M::hard[k]) {
                        step_hard += d;
                    } else if (M::penalty_group[k] >= 0) {
                        step_group[static_cast<size_t>(M::penalty_group[k])] += d;
                    }
                }
            }
            total += step_total;
            hard += step_hard;
            for (int g = 0; g < M::ngroups; ++g) group[static_cast<size_t>(g)] += step_group[static_cast<size_t>(g)];
            if (!x.allFinite()) {
                finite_states = false;
            }
            if (trajectory) {
                trajectory->push_back(x);
            }
        }
        ev.cost = M::dt * sum + (M::has_terminal ? M::terminal(x, r, p) : 0.0);
        for (int g = 0; g < M::ngroups; ++g) {
            ev.cost += M::group_weight[static_cast<size_t>(g)] * group[static_cast<size_t>(g)];
        }
        ev.hard = hard;
        ev.violation = M::all_soft ? total : hard;
        ev.finite = finite_states && std::isfinite(ev.cost) && std::isfinite(total);
        return ev;
    }

    // The selection's order (docs/design.md, Selection): feasible (V_hard = 0) before
    // infeasible, then least J, resp. least V_hard; a tie keeps the earlier (lower index).
    static bool better(const Evaluation<M> &a, const Evaluation<M> &best)
    {
        const bool fa = a.hard == 0.0;
        const bool fb = best.hard == 0.0;
        if (fa != fb) return fa;
        return fa ? a.cost < best.cost : a.hard < best.hard;
    }

    // One control step (docs/design.md, Feasibility and violation to Non-finite
    // predictions); the input to apply goes to u[0..nu).
    int step(const State &x, const State &r, double *u)
    {
        if (!x.allFinite() || !r.allFinite()) {
            predicted_ = false;
            return bad_input(u);
        }
        if (nd_ > 0 && predicted_) {
            const State e = x - x_pred_;
            for (int j = 0; j < nd_; ++j) {
                double& d = params_[static_cast<size_t>(M::npar - nd_ + j)];
                double s = d;
                for (int i = 0; i < M::nx; ++i) s += gain_[static_cast<size_t>(j * M::nx + i)] * e(i);
                d = std::min(std::max(s, d_lo_[static_cast<size_t>(j)]), d_hi_[static_cast<size_t>(j)]);
            }
        }
        std::vector<Input> cand = candidates(u_prev_, alpha_);
        cand.reserve(static_cast<size_t>(kTotal));
        int best = -1;
        Evaluation<M> best_ev;
        const auto score = [&](int i) {
            const Evaluation<M> ev = evaluate(x, cand[static_cast<size_t>(i)], u_prev_, r, params_);
            if (ev.finite && (best < 0 || better(ev, best_ev))) {
                best = i;
                best_ev = ev;
            }
        };
        for (int i = 0; i < M::ncand; ++i) score(i);
        // Refinement rounds (docs/design.md, Refinement rounds): 2 nu midpoints around the
        // best so far, towards the nearest value below and above it of each input among
        // all candidates evaluated before the round.
        for (int round = 0; round < M::refine; ++round) {
            const int before = static_cast<int>(cand.size());
            const Input b = cand[static_cast<size_t>(best >= 0 ? best : 0)];
            for (int j = 0; j < M::nu; ++j) {
                for (int side = 0; side < 2; ++side) {
                    bool found = false;
                    double near = 0.0;
                    for (int k = 0; k < before; ++k) {
                        const double v = cand[static_cast<size_t>(k)](j);
                        const bool beyond = side == 0 ? v < b(j) : v > b(j);
                        if (beyond && (!found || (side == 0 ? v > near : v < near))) {
                            near = v;
                            found = true;
                        }
                    }
                    Input c = b;
                    if (found) c(j) = clamp(j, 0.5 * (b(j) + near));
                    cand.push_back(c);
                }
            }
            for (int i = before; i < static_cast<int>(cand.size()); ++i) score(i);
        }
        if (best < 0) {
            predicted_ = false;
            return bad_input(u, kDiverged);
        }
        const Input &chosen = cand[static_cast<size_t>(best)];
        for (int j = 0; j < M::nu; ++j) u[j] = chosen(j);
        u_prev_ = chosen;
        if (nd_ > 0) {
            x_pred_ = mptsc_int::step<M>(x, chosen, params_);
            // as the C: a non-finite prediction is none (it would make d_hat NaN)
            predicted_ = x_pred_.allFinite();
        }
        index_ = best;
        cost_ = best_ev.cost;
        violation_ = best_ev.violation;
        return best_ev.hard == 0.0 ? kOk : kInfeasible;
    }

    // Run-time parameters (docs/design.md, Run-time parameters): all or nothing.
    static bool acceptable(const double *p)
    {
        for (int k = 0; k < M::npar; ++k) {
            const size_t i = static_cast<size_t>(k);
            if (!std::isfinite(p[k])) return false;
            if (M::param_has_range[i] && (p[k] < M::param_min[i] || p[k] > M::param_max[i])) return false;
        }
        return true;
    }

    bool set_params(const double *p)
    {
        if (!acceptable(p)) return false;
        for (int k = 0; k < M::npar; ++k) params_[static_cast<size_t>(k)] = p[k];
        return true;
    }

    const Input &u_prev() const { return u_prev_; }
    void set_u_prev(const Input &u) { u_prev_ = u; }
    const Input &alpha() const { return alpha_; }
    void set_alpha(const Input &a) { alpha_ = a; }
    const Params &params() const { return params_; }
    int index() const { return index_; }
    double cost() const { return cost_; }
    double violation() const { return violation_; }

private:
    int bad_input(double *u, int status = kBadInput)
    {
        for (int j = 0; j < M::nu; ++j) u[j] = M::u_safe[static_cast<size_t>(j)];
        index_ = -1;
        cost_ = 0.0;
        violation_ = 0.0;
        return status;
    }

    Input u_prev_;
    Input alpha_;
    Params params_{};
    int nd_ = 0;
    std::vector<double> gain_, d_lo_, d_hi_;
    State x_pred_ = State::Zero();
    bool predicted_ = false;
    int index_;
    double cost_;
    double violation_;
};

}  // namespace mptsc_ref

#endif  // MPTSC_REFERENCE_HPP_
