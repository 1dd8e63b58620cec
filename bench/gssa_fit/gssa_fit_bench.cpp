// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Paper section 3.3.5: measures the GSSA of two spheres, A(1, r/R, d/R) / (4 pi), by Monte Carlo
// (isotropic lines through two uniform points on the sphere enclosing both, 100000 per pair) on
// a grid, fits sphocc's own closed form, and writes a CSV and a markdown table comparing the
// measurements with sum, union, hull, min, the paper's fit (as read in
// docs/paper_map.md#monte-carlo-gssa-and-the-papers-fit), the own fit and the exact quadrature.
//   gssa_fit_bench [--csv FILE] [--md FILE] [--lines N] [--seed K]
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <vector>

#include <sphocc/core/file.h>
#include <sphocc/math/rng.h>
#include <sphocc/math/sampling.h>
#include <sphocc/spheres/estimators.h>

using namespace sphocc;

namespace {

struct Row {
    double rho, delta;
    double measured = 0, sigma = 0;
    double sum = 0, uni = 0, hull = 0, min = 0, paper = 0, paperClamped = 0, own = 0,
           ownClamped = 0, exact = 0;
};

// A / (4 pi R^2) measured with n lines; R = 1 at the origin, r = rho at (delta, 0, 0).
void Measure(Row& row, size_t n, uint64_t seed) {
    double rho = row.rho, delta = row.delta;
    double lo = std::min(-1.0, delta - rho), hi = std::max(1.0, delta + rho);
    double re = 0.5 * (hi - lo);
    Vec3d centre(0.5 * (hi + lo), 0, 0);
    Vec3d c1(0, 0, 0), c2(delta, 0, 0);
    auto hits = [](const Vec3d& a, const Vec3d& d, const Vec3d& c, double r) {
        double t = std::clamp(Dot(c - a, d) / LengthSquared(d), 0.0, 1.0);
        return LengthSquared(a + d * t - c) <= r * r;
    };
    size_t nHit = 0;
    Rng rng(seed);
    for (size_t i = 0; i < n; ++i) {
        Vec3d a = centre + SampleUniformSphere(rng.UniformD(), rng.UniformD()) * re;
        Vec3d b = centre + SampleUniformSphere(rng.UniformD(), rng.UniformD()) * re;
        Vec3d d = b - a;
        if (hits(a, d, c1, 1.0) || hits(a, d, c2, rho)) nHit++;
    }
    double p = double(nHit) / double(n);
    row.measured = p * re * re;
    row.sigma = std::sqrt(p * (1 - p) / double(n)) * re * re;
}

// Own closed form: A / (4 pi R^2) = 1 + rho^2 f, f = e^a / (e^a + b rho^c), e = d/R - (1 - rho)
// the gap beyond containment (f = 0 when the small sphere is inside, f -> 1 far apart).
double OwnFit(const std::array<double, 3>& k, double rho, double delta) {
    double e = delta - (1.0 - rho);
    if (e <= 0) return 1.0;
    double ea = std::pow(e, k[0]);
    return 1.0 + rho * rho * ea / (ea + k[1] * std::pow(rho, k[2]));
}

// Nelder-Mead on a 3-parameter function.
std::array<double, 3> Minimise(const std::function<double(const std::array<double, 3>&)>& f,
                               std::array<double, 3> x0) {
    std::array<std::array<double, 3>, 4> p;
    std::array<double, 4> v;
    for (int i = 0; i < 4; ++i) {
        p[i] = x0;
        if (i > 0) p[i][i - 1] *= 1.3;
        v[i] = f(p[i]);
    }
    for (int it = 0; it < 4000; ++it) {
        std::array<int, 4> o = {0, 1, 2, 3};
        std::sort(o.begin(), o.end(), [&](int a, int b) { return v[a] < v[b]; });
        auto P = p;
        auto V = v;
        for (int i = 0; i < 4; ++i) {
            p[i] = P[o[i]];
            v[i] = V[o[i]];
        }
        std::array<double, 3> c{0, 0, 0};
        for (int i = 0; i < 3; ++i)
            for (int k = 0; k < 3; ++k) c[k] += p[i][k] / 3.0;
        auto along = [&](double t) {
            std::array<double, 3> x;
            for (int k = 0; k < 3; ++k) x[k] = c[k] + t * (p[3][k] - c[k]);
            return x;
        };
        auto xr = along(-1.0);
        double fr = f(xr);
        if (fr < v[0]) {
            auto xe = along(-2.0);
            double fe = f(xe);
            if (fe < fr)
                p[3] = xe, v[3] = fe;
            else
                p[3] = xr, v[3] = fr;
        } else if (fr < v[2]) {
            p[3] = xr, v[3] = fr;
        } else {
            auto xc = along(0.5);
            double fc = f(xc);
            if (fc < v[3]) {
                p[3] = xc, v[3] = fc;
            } else {
                for (int i = 1; i < 4; ++i) {
                    for (int k = 0; k < 3; ++k) p[i][k] = p[0][k] + 0.5 * (p[i][k] - p[0][k]);
                    v[i] = f(p[i]);
                }
            }
        }
        if (std::fabs(v[3] - v[0]) < 1e-14 * (1 + v[0])) break;
    }
    int best = int(std::min_element(v.begin(), v.end()) - v.begin());
    return p[best];
}

}  // namespace

int main(int argc, char** argv) {
    std::string csv = "gssa_fit.csv", md;
    size_t nLines = 100000;
    uint64_t seed = 1;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            std::printf("gssa_fit_bench [--csv FILE] [--md FILE] [--lines N] [--seed K]\n");
            return 0;
        }
        if (i + 1 >= argc) {
            std::fprintf(stderr, "missing value after %s\n", a.c_str());
            return 2;
        }
        if (a == "--csv" || a == "--out")
            csv = argv[++i];
        else if (a == "--md")
            md = argv[++i];
        else if (a == "--lines")
            nLines = std::strtoull(argv[++i], nullptr, 10);
        else if (a == "--seed")
            seed = std::strtoull(argv[++i], nullptr, 10);
        else {
            std::fprintf(stderr, "unknown option %s\n", a.c_str());
            return 2;
        }
    }
    if (md.empty()) md = csv.size() > 4 ? csv.substr(0, csv.size() - 4) + ".md" : csv + ".md";

    // Grid of r/R in (0, 1] and d/R, contained pairs included (all estimators are exact there).
    const double rhos[] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
    const double deltas[] = {0.1, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0, 4.0, 5.0};
    std::vector<Row> rows;
    for (double r : rhos)
        for (double d : deltas) rows.push_back(Row{r, d});
    tbb::parallel_for(size_t(0), rows.size(),
                      [&](size_t i) { Measure(rows[i], nLines, HashCombine(seed, i)); });
    const double f4 = 4.0 * kPiD;
    auto own = [&](const std::array<double, 3>& k) {
        double s = 0;
        for (const Row& r : rows) {
            double e = (OwnFit(k, r.rho, r.delta) - r.measured) / r.measured;
            s += e * e;
        }
        return s;
    };
    std::array<double, 3> k = Minimise(own, {1.5, 0.5, 1.0});
    for (Row& r : rows) {
        r.sum = GssaSum(1, r.rho, r.delta) / f4;
        r.uni = GssaUnion(1, r.rho, r.delta) / f4;
        r.hull = GssaHull(1, r.rho, r.delta) / f4;
        r.min = GssaMin(1, r.rho, r.delta) / f4;
        r.paper = GssaPaperFitRaw(1, r.rho, r.delta) / f4;
        r.paperClamped = GssaPaperFit(1, r.rho, r.delta) / f4;
        r.ownClamped = GssaFit(1, r.rho, r.delta) / f4;
        r.own = OwnFit(k, r.rho, r.delta);
        r.exact = GssaExactQuadrature(1, r.rho, r.delta) / f4;
    }

    std::string c =
        "r_over_R,d_over_R,measured,measured_sigma,sum,union,hull,min,paper_fit,"
        "paper_fit_clamped,own_fit,own_fit_clamped,exact\n";
    char buf[512];
    for (const Row& r : rows) {
        std::snprintf(buf, sizeof buf,
                      "%.3f,%.3f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", r.rho,
                      r.delta, r.measured, r.sigma, r.sum, r.uni, r.hull, r.min, r.paper,
                      r.paperClamped, r.own, r.ownClamped, r.exact);
        c += buf;
    }
    if (Status st = WriteFileAtomic(csv, c); !st) {
        std::fprintf(stderr, "%s\n", st.error().Message().c_str());
        return 1;
    }

    // Error summary: relative error against the measurement over the grid.
    struct Col {
        const char* name;
        double Row::*member;
    };
    const Col cols[] = {{"sum", &Row::sum},
                        {"union", &Row::uni},
                        {"hull", &Row::hull},
                        {"min(sum, union, hull)", &Row::min},
                        {"paper fit (raw)", &Row::paper},
                        {"paper fit, clamped", &Row::paperClamped},
                        {"own fit", &Row::own},
                        {"own fit, clamped (--area fit)", &Row::ownClamped},
                        {"exact (quadrature)", &Row::exact}};
    std::string m = "# GSSA of two spheres: Monte Carlo against the estimators (paper 3.3.5)\n\n";
    std::snprintf(buf, sizeof buf,
                  "Values are A(1, r/R, d/R) / (4 pi); %zu lines per pair (seed %llu), "
                  "%zu pairs. Own fit: A/(4 pi R^2) = 1 + rho^2 e^a / (e^a + b rho^c), "
                  "e = d/R - (1 - rho), a = %.4f, b = %.4f, c = %.4f.\n\n",
                  nLines, (unsigned long long)seed, rows.size(), k[0], k[1], k[2]);
    m += buf;
    m += "| estimator | mean abs rel error | max abs rel error | mean signed rel error |\n"
         "|---|---|---|---|\n";
    for (const Col& col : cols) {
        double sa = 0, mx = 0, ss = 0;
        for (const Row& r : rows) {
            double e = (r.*col.member - r.measured) / r.measured;
            sa += std::fabs(e);
            ss += e;
            mx = std::max(mx, std::fabs(e));
        }
        std::snprintf(buf, sizeof buf, "| %s | %.4f | %.4f | %+.4f |\n", col.name, sa / rows.size(),
                      mx, ss / rows.size());
        m += buf;
    }
    m += "\n| r/R | d/R | measured | sum | union | hull | min | paper fit | own fit | exact |\n"
         "|---|---|---|---|---|---|---|---|---|---|\n";
    for (const Row& r : rows) {
        std::snprintf(buf, sizeof buf,
                      "| %.2f | %.2f | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f |\n",
                      r.rho, r.delta, r.measured, r.sum, r.uni, r.hull, r.min, r.paper, r.own,
                      r.exact);
        m += buf;
    }
    if (Status st = WriteFileAtomic(md, m); !st) {
        std::fprintf(stderr, "%s\n", st.error().Message().c_str());
        return 1;
    }
    std::printf("own fit a = %.6f b = %.6f c = %.6f\nwrote %s and %s\n", k[0], k[1], k[2],
                csv.c_str(), md.c_str());
    return 0;
}
