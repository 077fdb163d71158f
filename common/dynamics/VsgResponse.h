#pragma once
// Closed-form response of one VSG (VsgParams.h) to a load step dP and a step of its
// frequency reference (shift) d_shift taken together at t = 0, from equilibrium.
//
// With n(t) the normalized load-step response of VsgStepResponse.h (n(0) = 0, n(inf) = 1)
// and wn^2 = (D + k_f) / (2 H T_g), the model's equations give, by superposition,
//   f(t) - f(0-) = dF_qss n(t) + d_shift (1 - n'(t) / (wn^2 T_g)),
// dF_qss = -f* dP / (S (D + k_f)). The shift term: a reference step leaves the rotor's
// frequency where it was and displaces the deviation that the VSG measures from its
// reference by -d_shift; its free response has the transfer function
// (s + 1/T_g) / (s^2 + 2 sigma s + wn^2), which is n'(t) / (wn^2 T_g). So a shift moves the
// frequency with a RoCoF of d_shift D / (2 H) at t = 0+ (not 0), and overshoots by a factor
// of its own, not the load step's (1 + gamma).
//
// Every term is one second-order transient e^{-sigma t}(P cos wd t + Q sin wd t) (or its
// real-root forms), closed under d/dt, so the extremes of the deviation and of its rate are
// found exactly: at t = 0, at t = inf, or where the derivative's transient vanishes (its
// first two zeros; later extremes lie inside an envelope that only decays).
//
// frequencyRows() turns the same algebra into linear rows for the MILP: the deviation is
// u(t) dP + v(t) d_shift, so "|deviation| <= L for all t" is one row per point (u(t), v(t))
// on the convex hull of that curve (the only t that can be binding for some (dP, d_shift)).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "common/dynamics/VsgParams.h"

namespace gei::dynamics {

// x(t) = c0 + e^{-sigma t}(P cos wd t + Q sin wd t)   (under-damped)
//       = c0 + P e^{r1 t} + Q e^{r2 t}                 (over-damped)
//       = c0 + e^{-sigma t}(P + Q t)                   (critically damped)
class SecondOrderTransient {
 public:
  enum class Kind { kUnder, kCritical, kOver };

  // The poles of the VSG: s^2 + 2 sigma s + wn^2 = 0.
  static SecondOrderTransient ofPoles(double sigma, double wn2) {
    SecondOrderTransient t;
    t.sigma_ = sigma;
    const double disc = sigma * sigma - wn2;
    if (disc < -1e-9 * wn2) {
      t.kind_ = Kind::kUnder;
      t.wd_ = std::sqrt(-disc);
    } else if (disc > 1e-9 * wn2) {
      t.kind_ = Kind::kOver;
      t.r1_ = -sigma + std::sqrt(disc);
      t.r2_ = -sigma - std::sqrt(disc);
    } else {
      t.kind_ = Kind::kCritical;
    }
    return t;
  }
  SecondOrderTransient with(double c0, double p, double q) const {
    SecondOrderTransient t = *this;
    t.c0_ = c0, t.p_ = p, t.q_ = q;
    return t;
  }
  Kind kind() const { return kind_; }
  double sigma() const { return sigma_; }
  double dampedFrequency() const { return wd_; }
  double finalValue() const { return c0_; }
  double p() const { return p_; }
  double q() const { return q_; }

  double operator()(double t) const {
    switch (kind_) {
      case Kind::kUnder:
        return c0_ + std::exp(-sigma_ * t) * (p_ * std::cos(wd_ * t) + q_ * std::sin(wd_ * t));
      case Kind::kOver:
        return c0_ + p_ * std::exp(r1_ * t) + q_ * std::exp(r2_ * t);
      case Kind::kCritical:
        return c0_ + std::exp(-sigma_ * t) * (p_ + q_ * t);
    }
    return c0_;
  }
  SecondOrderTransient derivative() const {
    switch (kind_) {
      case Kind::kUnder:
        return with(0.0, -sigma_ * p_ + wd_ * q_, -sigma_ * q_ - wd_ * p_);
      case Kind::kOver:
        return with(0.0, r1_ * p_, r2_ * q_);
      case Kind::kCritical:
        return with(0.0, q_ - sigma_ * p_, -sigma_ * q_);
    }
    return with(0.0, 0.0, 0.0);
  }
  // Times t > 0 where the transient part is zero: the first two (under-damped), the one
  // real root if any (otherwise).
  std::vector<double> firstZeros() const {
    std::vector<double> z;
    switch (kind_) {
      case Kind::kUnder: {
        if (p_ == 0.0 && q_ == 0.0) break;
        // P cos x + Q sin x = R cos(x - phi): zero at x = phi + pi/2 + m pi.
        double x = std::atan2(q_, p_) + std::numbers::pi / 2.0;
        while (x <= 1e-12) x += std::numbers::pi;
        while (x - std::numbers::pi > 1e-12) x -= std::numbers::pi;
        z = {x / wd_, (x + std::numbers::pi) / wd_};
        break;
      }
      case Kind::kOver:
        if (p_ != 0.0 && -q_ / p_ > 1.0) z.push_back(std::log(-q_ / p_) / (r1_ - r2_));
        break;
      case Kind::kCritical:
        if (q_ != 0.0 && -p_ / q_ > 0.0) z.push_back(-p_ / q_);
        break;
    }
    return z;
  }
  // The smallest and largest value over t >= 0 (t = 0, t = inf and the extrema).
  std::pair<double, double> range() const {
    double lo = std::min((*this)(0.0), c0_), hi = std::max((*this)(0.0), c0_);
    for (double t : derivative().firstZeros()) {
      const double v = (*this)(t);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    return {lo, hi};
  }

 private:
  Kind kind_ = Kind::kUnder;
  double sigma_ = 0.0, wd_ = 0.0, r1_ = 0.0, r2_ = 0.0;
  double c0_ = 0.0, p_ = 0.0, q_ = 0.0;
};

class VsgResponse {
 public:
  // dp_kw > 0 is a load increase (frequency falls); d_shift_hz > 0 raises the reference.
  VsgResponse(const VsgParams& p, double dp_kw, double d_shift_hz, double f_nom_hz = kNominalFrequencyHz) {
    validate(p, "VsgResponse");
    const double k = p.damping_pu + p.droop_pu, tg = p.governor_tau_s;
    const double wn2 = k / (2.0 * p.inertia_h_s * tg);
    const double sigma = 0.5 * (1.0 / tg + p.damping_pu / (2.0 * p.inertia_h_s));
    const auto poles = SecondOrderTransient::ofPoles(sigma, wn2);
    // n(t) = 1 + transient with n(0) = 0 and n'(0) = wn^2 T_g.
    SecondOrderTransient n;
    switch (poles.kind()) {
      case SecondOrderTransient::Kind::kUnder:
        n = poles.with(1.0, -1.0, (wn2 * tg - sigma) / poles.dampedFrequency());
        break;
      case SecondOrderTransient::Kind::kOver: {
        // P + Q = -1, r1 P + r2 Q = wn^2 T_g.
        const double r1 = -sigma + std::sqrt(sigma * sigma - wn2), r2 = -sigma - std::sqrt(sigma * sigma - wn2);
        const double pp = (wn2 * tg + r2) / (r1 - r2);
        n = poles.with(1.0, pp, -1.0 - pp);
        break;
      }
      case SecondOrderTransient::Kind::kCritical:
        n = poles.with(1.0, -1.0, wn2 * tg - sigma);
        break;
    }
    const double qss = -f_nom_hz * dp_kw / (p.s_rated_kva * k);
    // dF_qss n(t) + d_shift (1 - n'(t) / (wn^2 T_g)): one transient on the same poles.
    const auto dn = n.derivative();
    const double b = d_shift_hz / (wn2 * tg);
    dev_ = n.with(qss + d_shift_hz, qss * n.p() - b * dn.p(), qss * n.q() - b * dn.q());
    damping_ratio_ = sigma / std::sqrt(wn2);
  }

  // f(t) - f(0-), Hz, t >= 0.
  double deviationHz(double t_s) const { return dev_(t_s); }
  // df/dt, Hz/s, t >= 0.
  double rateHzPerS(double t_s) const { return dev_.derivative()(t_s); }
  double qssDeviationHz() const { return dev_.finalValue(); }
  // Lowest and highest f(t) - f(0-) over t >= 0 (the nadir and the zenith; 0 included).
  double lowestHz() const { return dev_.range().first; }
  double highestHz() const { return dev_.range().second; }
  // The first t > 0 where df/dt = 0 (the first extremum); infinity if there is none.
  double firstExtremumTime_s() const {
    const auto z = dev_.derivative().firstZeros();
    return z.empty() ? std::numeric_limits<double>::infinity() : z.front();
  }
  double dampingRatio() const { return damping_ratio_; }
  // The largest |df/dt| over t >= 0, signed.
  double peakRateHzPerS() const {
    const auto [lo, hi] = dev_.derivative().range();
    return std::abs(lo) > std::abs(hi) ? lo : hi;
  }

 private:
  SecondOrderTransient dev_;
  double damping_ratio_ = 0.0;
};

// Points (u, v) such that, for every (dP, d_shift), the largest and the smallest deviation
// (or rate) over t >= 0 are at most the largest and at least the smallest of
// u dP_kw + v d_shift_hz over the points: the MILP bounds that expression at each point.
// The curve t -> (u(t), v(t)) (t = inf included) is sampled densely, and its convex hull
// is enclosed by the polygon of `sides` tangent lines at evenly spaced directions (in
// coordinates scaled to the curve's extent): never optimistic, and conservative by
// 0.9-2.8 % of the largest excursion at 32 sides on the cases of VsgResponseTest.
struct ResponsePoint {
  double per_kw = 0.0;  // u
  double per_hz = 0.0;  // v
};
enum class ResponseQuantity { kDeviation, kRate };
inline std::vector<ResponsePoint> responseHull(const VsgParams& p, ResponseQuantity what, int sides = 32,
                                               double f_nom_hz = kNominalFrequencyHz, int samples = 6000,
                                               double pad = 1e-4) {
  const VsgResponse load(p, 1.0, 0.0, f_nom_hz), shift(p, 0.0, 1.0, f_nom_hz);
  const double k = p.damping_pu + p.droop_pu;
  const double wn2 = k / (2.0 * p.inertia_h_s * p.governor_tau_s);
  const double sigma = 0.5 * (1.0 / p.governor_tau_s + p.damping_pu / (2.0 * p.inertia_h_s));
  // The slowest mode decays as e^{-(sigma - sqrt(sigma^2 - wn^2))t}: sample 20 of its time constants.
  const double slow = sigma * sigma > wn2 ? sigma - std::sqrt(sigma * sigma - wn2) : sigma;
  const double t_end = std::min(20.0 / slow, 3600.0);
  std::vector<ResponsePoint> pts;
  for (int i = 0; i <= samples; ++i) {
    // Denser near t = 0, where the rate and the first extremum are.
    const double x = static_cast<double>(i) / samples;
    const double t = t_end * x * x;
    if (what == ResponseQuantity::kDeviation)
      pts.push_back({load.deviationHz(t), shift.deviationHz(t)});
    else
      pts.push_back({load.rateHzPerS(t), shift.rateHzPerS(t)});
  }
  if (what == ResponseQuantity::kDeviation) pts.push_back({load.qssDeviationHz(), shift.qssDeviationHz()});
  pts.push_back({0.0, 0.0});  // the rate at t = inf; the deviation at t = 0
  double su = 0.0, sv = 0.0;  // the curve's extent per axis, to scale directions
  for (const auto& q : pts) su = std::max(su, std::abs(q.per_kw)), sv = std::max(sv, std::abs(q.per_hz));
  su = su > 0.0 ? su : 1.0, sv = sv > 0.0 ? sv : 1.0;
  // Support of the sampled curve along direction m (in scaled coordinates), padded.
  std::vector<double> cx(sides), cy(sides), h(sides);
  for (int m = 0; m < sides; ++m) {
    const double th = 2.0 * std::numbers::pi * m / sides;
    cx[m] = std::cos(th) / su, cy[m] = std::sin(th) / sv;
    double best = -std::numeric_limits<double>::infinity();
    for (const auto& q : pts) best = std::max(best, cx[m] * q.per_kw + cy[m] * q.per_hz);
    h[m] = best + pad;
  }
  // Vertices of the enclosing polygon: where adjacent tangent lines meet.
  std::vector<ResponsePoint> poly;
  for (int m = 0; m < sides; ++m) {
    const int n = (m + 1) % sides;
    const double det = cx[m] * cy[n] - cy[m] * cx[n];
    const ResponsePoint v{(h[m] * cy[n] - cy[m] * h[n]) / det, (cx[m] * h[n] - h[m] * cx[n]) / det};
    if (poly.empty() || std::abs(v.per_kw - poly.back().per_kw) > 1e-12 * su ||
        std::abs(v.per_hz - poly.back().per_hz) > 1e-12 * sv)
      poly.push_back(v);
  }
  return poly;
}

}  // namespace gei::dynamics
