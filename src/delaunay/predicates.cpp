// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Exact predicates: floating-point expansion arithmetic behind the filters of predicates_filter.h.
//
// An expansion is a sum of doubles e[0] + ... + e[n-1], nonoverlapping and sorted by increasing
// magnitude, with no zero components except a lone 0 for the value zero; its sign is the sign of
// its last component. TwoSum and TwoProduct (via FMA) are error-free transformations, so every
// expansion below holds the exact value of the determinant (Shewchuk 1997, sections 2.3-2.6).
// Buffer sizes are the worst-case component counts, so no allocation takes place.
#include "delaunay/predicates.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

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
    auto nextE = [&] {
        ++ei;
        en = ei < elen ? e[ei] : 0.0;
    };
    auto nextF = [&] {
        ++fi;
        fn = fi < flen ? f[fi] : 0.0;
    };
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

// When the n values are all integer multiples of one power of two 2^q with quotients below
// 2^maxBits in magnitude, writes the quotients and returns true. The usual case for grids and
// other lattice input, whose exact determinants then fit a 128-bit integer.
bool ScaledIntegers(const double* v, int n, int maxBits, int64_t* out) {
    // v = +-mant 2^exp with an integer significand (bit patterns: no library calls here).
    uint64_t mant[12];
    int exp[12];
    int lo = 1 << 20, hi = -(1 << 20);
    for (int i = 0; i < n; ++i) {
        const uint64_t bits = std::bit_cast<uint64_t>(v[i]);
        const int field = int((bits >> 52) & 0x7ff);
        const uint64_t frac = bits & ((uint64_t(1) << 52) - 1);
        mant[i] = field == 0 ? frac : frac | (uint64_t(1) << 52);
        exp[i] = (field == 0 ? 1 : field) - 1075;
        if (mant[i] == 0) continue;
        lo = std::min(lo, exp[i] + int(std::countr_zero(mant[i])));
        hi = std::max(hi, exp[i] + int(std::bit_width(mant[i])));
    }
    if (hi == -(1 << 20)) lo = hi = 0;  // all zero
    if (hi - lo > maxBits) return false;
    for (int i = 0; i < n; ++i) {
        if (mant[i] == 0) {
            out[i] = 0;
            continue;
        }
        const int sh = exp[i] - lo;  // in [-52, maxBits]; the bits shifted out when < 0 are zero
        const int64_t q = int64_t(sh >= 0 ? mant[i] << sh : mant[i] >> -sh);
        out[i] = v[i] < 0 ? -q : q;
    }
    return true;
}

using I128 = __int128;

int SignOf(I128 v) { return v > 0 ? 1 : (v < 0 ? -1 : 0); }

// det[p; q; r] for integer rows.
I128 Det3Int(const int64_t* p, const int64_t* q, const int64_t* r) {
    return I128(p[2]) * (I128(q[0]) * r[1] - I128(r[0]) * q[1]) -
           I128(q[2]) * (I128(p[0]) * r[1] - I128(r[0]) * p[1]) +
           I128(r[2]) * (I128(p[0]) * q[1] - I128(q[0]) * p[1]);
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
        // Quotients below 2^40: each of the six products is below 2^120, the sum below 2^123.
        const double v[9] = {ad.x, ad.y, ad.z, bd.x, bd.y, bd.z, cd.x, cd.y, cd.z};
        int64_t iv[9];
        if (ScaledIntegers(v, 9, 40, iv)) return -SignOf(Det3Int(iv, iv + 3, iv + 6));
        double h[24];
        const int n = Det3(ad, bd, cd, h);
        return -Sign(n, h);  // det[a-d; b-d; c-d] is Shewchuk's sign, the negation of ours
    }
    double h[96];
    const int n = OrientRaw(a, b, c, d, h);
    return Sign(n, h);
}

int InSphereExact(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d, const Vec3d& e) {
    Vec3d ae, be, ce, de;
    if (ExactDiff(a, e, ae) && ExactDiff(b, e, be) && ExactDiff(c, e, ce) && ExactDiff(d, e, de)) {
        // Quotients below 2^24: lifts below 3 2^48, minors below 6 2^72, the four terms' sum
        // below 72 2^120 < 2^127.
        const double v[12] = {ae.x, ae.y, ae.z, be.x, be.y, be.z,
                              ce.x, ce.y, ce.z, de.x, de.y, de.z};
        int64_t iv[12];
        if (ScaledIntegers(v, 12, 24, iv)) {
            const int64_t* r[4] = {iv, iv + 3, iv + 6, iv + 9};
            I128 det = 0;
            for (int i = 0; i < 4; ++i) {
                const int64_t* o[3];
                for (int k = 0, m = 0; k < 4; ++k)
                    if (k != i) o[m++] = r[k];
                const I128 lift =
                    I128(r[i][0]) * r[i][0] + I128(r[i][1]) * r[i][1] + I128(r[i][2]) * r[i][2];
                const I128 term = lift * Det3Int(o[0], o[1], o[2]);
                det += (i % 2 == 0) ? -term : term;
            }
            return -SignOf(det);
        }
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
    return InSphereTieBreak(a, b, c, d, e);
}

int InSphereTieBreak(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d,
                     const Vec3d& e) {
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
