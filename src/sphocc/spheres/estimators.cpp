// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// GSSA estimators (paper 3.3.2-3.3.5), sphocc's exact line-measure estimator, and the merge rule.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <vector>

#include <sphocc/spheres/estimators.h>

namespace sphocc {
namespace {

constexpr double kFourPi = 4.0 * kPiD;

void Order(double& R, double& r) {
    if (r > R) std::swap(R, r);
}

// Gauss-Legendre nodes and weights on [0, 1], computed once by Newton's method on P_n.
template <int N>
struct GaussLegendre {
    std::array<double, N> x{}, w{};
    GaussLegendre() {
        for (int i = 0; i < N; ++i) {
            double z = std::cos(kPiD * (i + 0.75) / (N + 0.5));
            double dp = 0;
            for (int it = 0; it < 100; ++it) {
                double p0 = 1, p1 = 0;
                for (int k = 1; k <= N; ++k) {
                    double p2 = p1;
                    p1 = p0;
                    p0 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p2) / k;
                }
                dp = N * (z * p0 - p1) / (z * z - 1.0);
                double dz = p0 / dp;
                z -= dz;
                if (std::fabs(dz) < 1e-15) break;
            }
            x[i] = 0.5 * (1.0 - z);
            w[i] = 1.0 / ((1.0 - z * z) * dp * dp);
        }
    }
};

// Fraction of the disk of radius r covered by the disk of radius R >= r at centre distance s.
double LensFraction(double R, double r, double s) {
    if (s >= R + r) return 0.0;
    if (s <= R - r) return 1.0;
    double c1 = std::clamp((s * s + r * r - R * R) / (2.0 * s * r), -1.0, 1.0);
    double c2 = std::clamp((s * s + R * R - r * r) / (2.0 * s * R), -1.0, 1.0);
    double k = (-s + r + R) * (s + r - R) * (s - r + R) * (s + r + R);
    double area = r * r * std::acos(c1) + R * R * std::acos(c2) - 0.5 * std::sqrt(std::max(0.0, k));
    return std::clamp(area / (kPiD * r * r), 0.0, 1.0);
}

// f = (A - 4 pi R^2) / (4 pi r^2) = 1 - integral over mu = cos(theta) in [0, 1] of the fraction of
// the small ball's shadow disk covered by the large one's, for lines at angle theta to the axis.
// Requires R >= r > 0 and d > R - r.
double ExactExcessFraction(double R, double r, double d) {
    static const GaussLegendre<48> gl;
    double mu1 = d > R + r ? std::sqrt(1.0 - ((R + r) / d) * ((R + r) / d)) : 0.0;
    double mu2 = std::sqrt(std::max(0.0, 1.0 - ((R - r) / d) * ((R - r) / d)));
    // Smoothstep substitution: the covered fraction has square-root kinks at both ends.
    double integral = 1.0 - mu2;
    double span = mu2 - mu1;
    if (span > 0) {
        double sum = 0;
        for (int i = 0; i < 48; ++i) {
            double t = gl.x[i];
            double mu = mu1 + span * t * t * (3.0 - 2.0 * t);
            double jac = span * 6.0 * t * (1.0 - t);
            double s = d * std::sqrt(std::max(0.0, 1.0 - mu * mu));
            sum += gl.w[i] * jac * LensFraction(R, r, s);
        }
        integral += sum;
    }
    return std::clamp(1.0 - integral, 0.0, 1.0);
}

// Table of ExactExcessFraction over rho = r/R in [0, 1] and x = sqrt(e / (e + 1)) in [0, 1], with
// e = (d - (R - r)) / R the gap beyond containment (x = 1: infinitely far apart, f = 1).
struct ExactTable {
    static constexpr int kRho = 65, kX = 257;
    std::vector<double> f;
    ExactTable() : f(size_t(kRho) * kX) {
        for (int i = 0; i < kRho; ++i) {
            double rho = std::max(1e-6, double(i) / (kRho - 1));
            for (int j = 0; j < kX; ++j) {
                double x = double(j) / (kX - 1);
                double value;
                if (j == 0) {
                    value = 0.0;
                } else if (j == kX - 1) {
                    value = 1.0;
                } else {
                    double e = x * x / (1.0 - x * x);
                    value = ExactExcessFraction(1.0, rho, e + 1.0 - rho);
                }
                f[size_t(i) * kX + j] = value;
            }
        }
    }
    double Lookup(double rho, double x) const {
        double u = std::clamp(rho, 0.0, 1.0) * (kRho - 1);
        double v = std::clamp(x, 0.0, 1.0) * (kX - 1);
        int i = std::min(int(u), kRho - 2), j = std::min(int(v), kX - 2);
        double fu = u - i, fv = v - j;
        const double* row0 = &f[size_t(i) * kX + j];
        const double* row1 = row0 + kX;
        return (1 - fu) * ((1 - fv) * row0[0] + fv * row0[1]) +
               fu * ((1 - fv) * row1[0] + fv * row1[1]);
    }
};

}  // namespace

const char* ToString(MergeDistance d) {
    switch (d) {
        case MergeDistance::D1:
            return "d1";
        case MergeDistance::D2:
            return "d2";
        case MergeDistance::Cover:
            return "cover";
    }
    return "?";
}

const char* ToString(AreaEstimator a) {
    switch (a) {
        case AreaEstimator::Min:
            return "min";
        case AreaEstimator::Sum:
            return "sum";
        case AreaEstimator::Union:
            return "union";
        case AreaEstimator::Hull:
            return "hull";
        case AreaEstimator::Fit:
            return "fit";
        case AreaEstimator::Exact:
            return "exact";
    }
    return "?";
}

bool ParseMergeDistance(const char* s, MergeDistance* out) {
    for (MergeDistance d : {MergeDistance::D1, MergeDistance::D2, MergeDistance::Cover}) {
        if (std::strcmp(s, ToString(d)) == 0) {
            *out = d;
            return true;
        }
    }
    return false;
}

bool ParseAreaEstimator(const char* s, AreaEstimator* out) {
    for (AreaEstimator a : {AreaEstimator::Min, AreaEstimator::Sum, AreaEstimator::Union,
                            AreaEstimator::Hull, AreaEstimator::Fit, AreaEstimator::Exact}) {
        if (std::strcmp(s, ToString(a)) == 0) {
            *out = a;
            return true;
        }
    }
    return false;
}

double GssaSum(double R, double r, double d) { return kFourPi * (R * R + r * r); }

// Section 3.3.3: the spheres cut each other in a plane at signed distances a from the larger
// centre and b from the smaller one (a + b = d); each contributes the part outside the other.
double GssaUnion(double R, double r, double d) {
    Order(R, r);
    if (d <= R - r) return kFourPi * R * R;
    if (d >= R + r) return GssaSum(R, r, d);
    double a = (R * R - r * r + d * d) / (2.0 * d);
    double b = d - a;  // negative when the plane lies beyond the smaller centre
    return 2.0 * kPiD * R * (R + a) + 2.0 * kPiD * r * (r + b);
}

// Section 3.3.4: two spherical caps joined by the lateral surface of the tangent cone frustum.
double GssaHull(double R, double r, double d) {
    Order(R, r);
    if (d <= R - r) return kFourPi * R * R;
    double cosAlpha = (R - r) / d;
    double l = std::sqrt(std::max(0.0, d * d - (R - r) * (R - r)));
    double sinAlpha = l / d;
    double sR = 2.0 * kPiD * R * R * (1.0 + cosAlpha);
    double sr = 2.0 * kPiD * r * r * (1.0 - cosAlpha);
    double sC = kPiD * l * (r + R) * sinAlpha;
    return sR + sC + sr;
}

double GssaMin(double R, double r, double d) {
    return std::min({GssaSum(R, r, d), GssaUnion(R, r, d), GssaHull(R, r, d)});
}

// Section 3.3.5 as read in docs/paper_map.md#monte-carlo-gssa-and-the-papers-fit:
// A(1, rho, delta) / (4 pi) = 1.1824 0.42615^(1/delta) rho^1.972 + 0.991.
double GssaPaperFitRaw(double R, double r, double d) {
    Order(R, r);
    if (R <= 0) return 0.0;
    double rho = r / R, delta = d / R;
    double decay = delta > 0 ? std::pow(0.42615, 1.0 / delta) : 0.0;
    return kFourPi * R * R * (1.1824 * decay * std::pow(rho, 1.972) + 0.991);
}

double GssaPaperFit(double R, double r, double d) {
    Order(R, r);
    double lo = kFourPi * R * R;
    return std::clamp(GssaPaperFitRaw(R, r, d), lo, std::max(lo, GssaMin(R, r, d)));
}

// Coefficients from bench/gssa_fit (100000 lines per pair, 130 pairs, relative least squares).
double GssaOwnFitRaw(double R, double r, double d) {
    Order(R, r);
    if (R <= 0) return 0.0;
    constexpr double a = 2.045673, b = 0.943533, c = 1.109002;
    double rho = r / R, e = d / R - (1.0 - rho);
    if (e <= 0) return kFourPi * R * R;
    double ea = std::pow(e, a);
    return kFourPi * R * R * (1.0 + rho * rho * ea / (ea + b * std::pow(rho, c)));
}

double GssaFit(double R, double r, double d) {
    Order(R, r);
    double lo = kFourPi * R * R;
    return std::clamp(GssaOwnFitRaw(R, r, d), lo, std::max(lo, GssaMin(R, r, d)));
}

double GssaExactQuadrature(double R, double r, double d) {
    Order(R, r);
    if (r <= 0 || d <= R - r) return kFourPi * R * R;
    return kFourPi * (R * R + r * r * ExactExcessFraction(R, r, d));
}

double GssaExact(double R, double r, double d) {
    Order(R, r);
    if (r <= 0 || d <= R - r) return kFourPi * R * R;
    static const ExactTable table;
    double e = (d - (R - r)) / R;
    double x = std::isfinite(e) ? std::sqrt(e / (e + 1.0)) : 1.0;
    return kFourPi * (R * R + r * r * table.Lookup(r / R, x));
}

double Gssa(AreaEstimator estimator, double R, double r, double d) {
    switch (estimator) {
        case AreaEstimator::Min:
            return GssaMin(R, r, d);
        case AreaEstimator::Sum:
            return GssaSum(R, r, d);
        case AreaEstimator::Union:
            return GssaUnion(R, r, d);
        case AreaEstimator::Hull:
            return GssaHull(R, r, d);
        case AreaEstimator::Fit:
            return GssaFit(R, r, d);
        case AreaEstimator::Exact:
            return GssaExact(R, r, d);
    }
    return GssaMin(R, r, d);
}

double SphereDistance(MergeDistance kind, const SphereD& a, const SphereD& b, AreaEstimator area) {
    double d = Distance(a.centre, b.centre);
    if (kind == MergeDistance::D1) return d;
    const double d2 = d - std::fabs(a.radius - b.radius);
    if (kind == MergeDistance::D2) return d2;
    return CoverDistance(a, b, d2, area);
}

double CoverDistance(const SphereD& a, const SphereD& b, double d2, AreaEstimator area) {
    if (d2 <= 0) return kCoverD2Weight * d2;
    const SphereD m = MergePair(a, b, area);
    const double reach =
        std::max(Distance(m.centre, a.centre) + a.radius, Distance(m.centre, b.centre) + b.radius);
    return std::max(reach - m.radius, 0.0) + kCoverD2Weight * d2;
}

SphereD MergePair(const SphereD& a, const SphereD& b, AreaEstimator estimator) {
    const SphereD& big = a.radius >= b.radius ? a : b;
    const SphereD& small = a.radius >= b.radius ? b : a;
    double R = big.radius, r = small.radius;
    double d = Distance(a.centre, b.centre);
    if (d <= R - r) return big;
    double area = Gssa(estimator, R, r, d);
    SphereD out;
    out.radius = std::max(R, std::sqrt(area / kFourPi));
    // Section 3.4: centre weighted by the convex hull's cap areas S_R and S_r.
    double cosAlpha = (R - r) / d;
    double wR = R * R * (1.0 + cosAlpha);
    double wr = r * r * (1.0 - cosAlpha);
    double sum = wR + wr;
    out.centre = sum > 0 ? (big.centre * wR + small.centre * wr) / sum : big.centre;
    return out;
}

}  // namespace sphocc
