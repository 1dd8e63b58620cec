// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Exact predicates: floating-point expansion arithmetic behind the filters of predicates_filter.h.
//
// An expansion is a sum of doubles e[0] + ... + e[n-1], nonoverlapping and sorted by increasing
// magnitude, with no zero components except a lone 0 for the value zero; its sign is the sign of
// its last component. TwoSum and TwoProduct (via FMA) are error-free transformations, so every
// expansion below holds the exact value of the determinant (Shewchuk 1997, sections 2.3-2.6).
// Buffer sizes are the worst-case component counts, so no allocation takes place.
#include <algorithm>
#include <cmath>

#include "delaunay/predicates.h"
#include "delaunay/predicates_filter.h"

namespace sphocc {
namespace {

inline void TwoSum(double a, double b, double& x, double& y) {
    x = a + b;
    const double bv = x - a;
    const double av = x - bv;
    y = (a - av) + (b - bv);
}

// Requires |a| >= |b| (or a == 0).
inline void FastTwoSum(double a, double b, double& x, double& y) {
    x = a + b;
    y = b - (x - a);
}

inline void TwoProduct(double a, double b, double& x, double& y) {
    x = a * b;
    y = std::fma(a, b, -x);
}

// h = e + f (Shewchuk's fast_expansion_sum_zeroelim). h needs elen + flen slots; h may not alias.
int Sum(int elen, const double* e, int flen, const double* f, double* h) {
    int ei = 0, fi = 0, hi = 0;
    double q, qn, hh;
    double en = e[0], fn = f[0];
    auto nextE = [&] { ++ei; en = ei < elen ? e[ei] : 0.0; };
    auto nextF = [&] { ++fi; fn = fi < flen ? f[fi] : 0.0; };
    if ((fn > en) == (fn > -en)) {
        q = en;
        nextE();
    } else {
        q = fn;
        nextF();
    }
    if (ei < elen && fi < flen) {
        if ((fn > en) == (fn > -en)) {
            FastTwoSum(en, q, qn, hh);
            nextE();
        } else {
            FastTwoSum(fn, q, qn, hh);
            nextF();
        }
        q = qn;
        if (hh != 0.0) h[hi++] = hh;
        while (ei < elen && fi < flen) {
            if ((fn > en) == (fn > -en)) {
                TwoSum(q, en, qn, hh);
                nextE();
            } else {
                TwoSum(q, fn, qn, hh);
                nextF();
            }
            q = qn;
            if (hh != 0.0) h[hi++] = hh;
        }
    }
    while (ei < elen) {
        TwoSum(q, en, qn, hh);
        nextE();
        q = qn;
        if (hh != 0.0) h[hi++] = hh;
    }
    while (fi < flen) {
        TwoSum(q, fn, qn, hh);
        nextF();
        q = qn;
        if (hh != 0.0) h[hi++] = hh;
    }
    if (q != 0.0 || hi == 0) h[hi++] = q;
    return hi;
}

// h = e * b (Shewchuk's scale_expansion_zeroelim). h needs 2 * elen slots.
int Scale(int elen, const double* e, double b, double* h) {
    double q, hh, p1, p0, s;
    TwoProduct(e[0], b, q, hh);
    int hi = 0;
    if (hh != 0.0) h[hi++] = hh;
    for (int i = 1; i < elen; ++i) {
        TwoProduct(e[i], b, p1, p0);
        TwoSum(q, p0, s, hh);
        if (hh != 0.0) h[hi++] = hh;
        FastTwoSum(p1, s, q, hh);
        if (hh != 0.0) h[hi++] = hh;
    }
    if (q != 0.0 || hi == 0) h[hi++] = q;
    return hi;
}

inline void Negate(int n, double* e) {
    for (int i = 0; i < n; ++i) e[i] = -e[i];
}

inline int Sign(int n, const double* e) {
    const double top = e[n - 1];
    return top > 0.0 ? 1 : (top < 0.0 ? -1 : 0);
}

// h = e * f; h needs 2 * elen * flen slots, tmp as many, scratch 2 * elen.
int Product(int elen, const double* e, int flen, const double* f, double* h, double* tmp,
            double* scratch) {
    int n = Scale(elen, e, f[0], h);
    for (int k = 1; k < flen; ++k) {
        const int s = Scale(elen, e, f[k], scratch);
        n = Sum(n, h, s, scratch, tmp);
        std::copy(tmp, tmp + n, h);
    }
    return n;
}

// Exact 2x2 minor u.x * v.y - v.x * u.y, up to 4 components.
int Minor2(const Vec3d& u, const Vec3d& v, double* h) {
    double p[2], q[2];
    TwoProduct(u.x, v.y, p[1], p[0]);
    TwoProduct(v.x, u.y, q[1], q[0]);
    q[0] = -q[0];
    q[1] = -q[1];
    const int np = p[0] != 0.0 ? 2 : 1;
    const int nq = q[0] != 0.0 ? 2 : 1;
    return Sum(np, p + 2 - np, nq, q + 2 - nq, h);
}

// Exact det[p; q; r] (3x3 over x, y, z) = pz m(q,r) - qz m(p,r) + rz m(p,q), up to 24 components.
int Det3(const Vec3d& p, const Vec3d& q, const Vec3d& r, double* h) {
    double mqr[4], mpr[4], mpq[4], t1[8], t2[8], t3[8], s12[16];
    const int n1 = Minor2(q, r, mqr);
    const int n2 = Minor2(p, r, mpr);
    const int n3 = Minor2(p, q, mpq);
    const int a = Scale(n1, mqr, p.z, t1);
    const int b = Scale(n2, mpr, -q.z, t2);
    const int c = Scale(n3, mpq, r.z, t3);
    const int ab = Sum(a, t1, b, t2, s12);
    return Sum(ab, s12, c, t3, h);
}

// Exact Orient3D determinant (our sign) from raw coordinates: the 4x4 determinant with a column of
// ones, expanded along that column: det3(b,c,d) - det3(a,c,d) + det3(a,b,d) - det3(a,b,c).
// Up to 96 components.
int OrientRaw(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d, double* h) {
    double m0[24], m1[24], m2[24], m3[24], s01[48], s23[48];
    const int n0 = Det3(b, c, d, m0);
    const int n1 = Det3(a, c, d, m1);
    const int n2 = Det3(a, b, d, m2);
    const int n3 = Det3(a, b, c, m3);
    Negate(n1, m1);
    Negate(n3, m3);
    const int s0 = Sum(n0, m0, n1, m1, s01);
    const int s1 = Sum(n2, m2, n3, m3, s23);
    return Sum(s0, s01, s1, s23, h);
}

// Exact |p|^2, up to 6 components.
int Lift(const Vec3d& p, double* h) {
    double x[2], y[2], z[2], xy[4];
    TwoProduct(p.x, p.x, x[1], x[0]);
    TwoProduct(p.y, p.y, y[1], y[0]);
    TwoProduct(p.z, p.z, z[1], z[0]);
    const int nx = x[0] != 0.0 ? 2 : 1;
    const int ny = y[0] != 0.0 ? 2 : 1;
    const int nz = z[0] != 0.0 ? 2 : 1;
    const int nxy = Sum(nx, x + 2 - nx, ny, y + 2 - ny, xy);
    return Sum(nxy, xy, nz, z + 2 - nz, h);
}

// True when every coordinate difference p - q is exactly representable.
inline bool ExactDiff(const Vec3d& p, const Vec3d& q, Vec3d& out) {
    double x, y;
    TwoSum(p.x, -q.x, x, y);
    if (y != 0.0) return false;
    out.x = x;
    TwoSum(p.y, -q.y, x, y);
    if (y != 0.0) return false;
    out.y = x;
    TwoSum(p.z, -q.z, x, y);
    if (y != 0.0) return false;
    out.z = x;
    return true;
}

// Exact 2D orientation of the projections (a.u, a.v), ... onto two axes, up to 12 components:
// (au bv - av bu) + (bu cv - bv cu) + (cu av - cv au).
int Orient2Raw(const Vec3d& a, const Vec3d& b, const Vec3d& c, int u, int v, double* h) {
    const Vec3d pa(a[u], a[v], 0.0), pb(b[u], b[v], 0.0), pc(c[u], c[v], 0.0);
    double m0[4], m1[4], m2[4], s[8];
    const int n0 = Minor2(pa, pb, m0);
    const int n1 = Minor2(pb, pc, m1);
    const int n2 = Minor2(pc, pa, m2);
    const int ns = Sum(n0, m0, n1, m1, s);
    return Sum(ns, s, n2, m2, h);
}

}  // namespace

bool PredicateCoordinateOk(double x) {
    if (!std::isfinite(x)) return false;
    const double m = std::fabs(x);
    return m == 0.0 || (m >= kPredicateMinAbs && m <= kPredicateMaxAbs);
}

int Orient3DExact(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d) {
    // Exact differences (the common case for grids and float-valued input) give a degree-3
    // polynomial in single doubles; otherwise expand the raw 4x4 determinant.
    Vec3d ad, bd, cd;
    if (ExactDiff(a, d, ad) && ExactDiff(b, d, bd) && ExactDiff(c, d, cd)) {
        double h[24];
        const int n = Det3(ad, bd, cd, h);
        return -Sign(n, h);  // det[a-d; b-d; c-d] is Shewchuk's sign, the negation of ours
    }
    double h[96];
    const int n = OrientRaw(a, b, c, d, h);
    return Sign(n, h);
}

int InSphereExact(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d,
                  const Vec3d& e) {
    Vec3d ae, be, ce, de;
    if (ExactDiff(a, e, ae) && ExactDiff(b, e, be) && ExactDiff(c, e, ce) &&
        ExactDiff(d, e, de)) {
        // Shewchuk's insphere on exact differences:
        //   -alift det3(b,c,d) + blift det3(a,c,d) - clift det3(a,b,d) + dlift det3(a,b,c).
        const Vec3d* r[4] = {&ae, &be, &ce, &de};
        double acc[1152], next[1152], term[288], tmp[288], scratch[48];
        int nacc = 0;
        for (int i = 0; i < 4; ++i) {
            const Vec3d* o[3];
            for (int k = 0, m = 0; k < 4; ++k)
                if (k != i) o[m++] = r[k];
            double det3[24], lift[6];
            const int nd = Det3(*o[0], *o[1], *o[2], det3);
            const int nl = Lift(*r[i], lift);
            int nt = Product(nd, det3, nl, lift, term, tmp, scratch);
            if (i % 2 == 0) Negate(nt, term);  // signs -, +, -, + for rows a, b, c, d
            if (nacc == 0) {
                std::copy(term, term + nt, acc);
                nacc = nt;
            } else {
                nacc = Sum(nacc, acc, nt, term, next);
                std::copy(next, next + nacc, acc);
            }
        }
        return -Sign(nacc, acc);
    }
    // Raw 5x5 determinant expanded along the lift column (our sign):
    //   -wa O(b,c,d,e) + wb O(a,c,d,e) - wc O(a,b,d,e) + wd O(a,b,c,e) - we O(a,b,c,d),
    // with O our Orient3D determinant and w the lifts.
    const Vec3d* p[5] = {&a, &b, &c, &d, &e};
    double acc[5760], next[5760], term[1152], tmp[1152], scratch[192];
    int nacc = 0;
    for (int i = 0; i < 5; ++i) {
        const Vec3d* o[4];
        for (int k = 0, m = 0; k < 5; ++k)
            if (k != i) o[m++] = p[k];
        double orient[96], lift[6];
        const int no = OrientRaw(*o[0], *o[1], *o[2], *o[3], orient);
        const int nl = Lift(*p[i], lift);
        int nt = Product(no, orient, nl, lift, term, tmp, scratch);
        if (i % 2 == 0) Negate(nt, term);
        if (nacc == 0) {
            std::copy(term, term + nt, acc);
            nacc = nt;
        } else {
            nacc = Sum(nacc, acc, nt, term, next);
            std::copy(next, next + nacc, acc);
        }
    }
    return Sign(nacc, acc);
}

int Orient3D(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d) {
    return detail::Orient3DFiltered(a, b, c, d);
}

int InSphere(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d, const Vec3d& e) {
    return detail::InSphereFiltered(a, b, c, d, e);
}

int InSphereSoS(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d, const Vec3d& e) {
    const int s = detail::InSphereFiltered(a, b, c, d, e);
    if (s != 0) return s;
    // Points from the largest perturbation (lexicographically largest) to the smallest.
    const Vec3d* p[5] = {&a, &b, &c, &d, &e};
    int order[5] = {0, 1, 2, 3, 4};
    std::sort(order, order + 5, [&](int i, int j) { return LexLess(*p[j], *p[i]); });
    for (int k : order) {
        if (k == 4) return -detail::Orient3DFiltered(a, b, c, d);
        const Vec3d* q[4] = {&a, &b, &c, &d};
        q[k] = &e;
        const int o = detail::Orient3DFiltered(*q[0], *q[1], *q[2], *q[3]);
        if (o != 0) return o;
    }
    return 0;  // unreachable: the loop returns at k == 4 at the latest
}

bool Collinear(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
    double h[12];
    for (int axis = 0; axis < 3; ++axis) {
        const int n = Orient2Raw(a, b, c, (axis + 1) % 3, (axis + 2) % 3, h);
        if (Sign(n, h) != 0) return false;
    }
    return true;
}

double Orient3DNaive(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d) {
    return Dot(Cross(b - a, c - a), d - a);
}

double InSphereNaive(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d,
                     const Vec3d& e) {
    const Vec3d r[4] = {a - e, b - e, c - e, d - e};
    double det = 0.0;
    for (int i = 0; i < 4; ++i) {
        const Vec3d* o[3];
        for (int k = 0, m = 0; k < 4; ++k)
            if (k != i) o[m++] = &r[k];
        const double d3 = Dot(*o[0], Cross(*o[1], *o[2]));
        const double term = LengthSquared(r[i]) * d3;
        det += (i % 2 == 0) ? -term : term;
    }
    return -det;
}

}  // namespace sphocc
