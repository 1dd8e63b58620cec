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
#include <bit>
#include <cmath>
#include <cstdint>

#include <sphocc/delaunay/predicates.h>
#include <sphocc/delaunay/predicates_filter.h>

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

// Shewchuk's insphere determinant of four difference rows taken as exact doubles:
//   -alift det3(b,c,d) + blift det3(a,c,d) - clift det3(a,b,d) + dlift det3(a,b,c),
// exactly, as an expansion in h (up to 1152 components). Returns its length.
int InSphereOnDiffs(const Vec3d* const r[4], double* h) {
    double next[1152], term[288], tmp[288], scratch[48];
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
            std::copy(term, term + nt, h);
            nacc = nt;
        } else {
            nacc = Sum(nacc, h, nt, term, next);
            std::copy(next, next + nacc, h);
        }
    }
    return nacc;
}

// Shewchuk's Two_Two_Diff: (a1 + a0) - (b1 + b0) exactly as x3 + x2 + x1 + x0; only the most
// significant component x3 is kept (the stage-C formula uses it as the 2x2 minor's value).
inline double TwoTwoDiffTop(double a1, double a0, double b1, double b0) {
    double i, j, zero, x0, x1, x2, x3;
    TwoSum(a0, -b0, i, x0);
    TwoSum(a1, i, j, zero);
    TwoSum(zero, -b1, i, x1);
    TwoSum(j, i, x3, x2);
    (void)x0;
    (void)x1;
    (void)x2;
    return x3;
}

inline double DiffTail(double a, double b, double x) {
    // The rounding error of x = fl(a - b): a - b = x + tail exactly (Shewchuk's Two_Diff_Tail).
    const double bvirt = a - x;
    const double avirt = x + bvirt;
    const double bround = bvirt - b;
    const double around = a - avirt;
    return around + bround;
}

// Our in-sphere sign from the integer difference rows iv[0..11] (quotients below 2^24, see
// InSphereExact).
int InSphereIntegers(const int64_t* iv) {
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
        if (ScaledIntegers(v, 12, 24, iv)) return InSphereIntegers(iv);
        double acc[1152];
        const Vec3d* r[4] = {&ae, &be, &ce, &de};
        return -Sign(InSphereOnDiffs(r, acc), acc);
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

namespace {

// A double-double value hi + lo with a bound on its absolute error: the exact value x satisfies
// |x - (hi + lo)| <= err, up to the rounding of err's own computation (sums and products of
// non-negative numbers, a relative excess below 2^-45 over the few dozen operations of one
// determinant, which the caller's final inflation covers). Inputs must keep every intermediate
// in the normal range (DoubleDoubleOk).
struct DD {
    double hi, lo, err;
};

inline DD DDProduct(double a, double b) {
    DD r;
    TwoProduct(a, b, r.hi, r.lo);  // exact
    r.err = 0.0;
    return r;
}

inline DD DDAdd(const DD& x, const DD& y) {
    double s, t;
    TwoSum(x.hi, y.hi, s, t);  // exact
    const double l = x.lo + y.lo;
    const double l2 = l + t;
    DD r;
    TwoSum(s, l2, r.hi, r.lo);  // exact
    r.err = (x.err + y.err) + detail::kEps * (std::fabs(l) + std::fabs(l2));
    return r;
}

inline DD DDNeg(const DD& x) { return {-x.hi, -x.lo, x.err}; }
inline DD DDSub(const DD& x, const DD& y) { return DDAdd(x, DDNeg(y)); }

inline DD DDMul(const DD& x, const DD& y) {
    double p1, p0;
    TwoProduct(x.hi, y.hi, p1, p0);  // exact
    const double u = x.hi * y.lo, v = x.lo * y.hi;
    const double c = u + v;
    const double c2 = p0 + c;
    DD r;
    TwoSum(p1, c2, r.hi, r.lo);  // exact
    // Dropped: x.lo * y.lo; rounded: u, v, c, c2; propagated: the operands' errors.
    const double ax = std::fabs(x.hi) + std::fabs(x.lo), ay = std::fabs(y.hi) + std::fabs(y.lo);
    r.err = ((ax + x.err) * y.err + ay * x.err) + std::fabs(x.lo * y.lo) +
            detail::kEps * (((std::fabs(u) + std::fabs(v)) + std::fabs(c)) + std::fabs(c2));
    return r;
}

inline DD DDScale(const DD& x, double a) { return DDMul(x, DD{a, 0.0, 0.0}); }

// Every difference 0 or of magnitude in [2^-180, 2^180]: then no product in the double-double
// determinant below underflows except in its last level (lift times 3x3 minor), where an underflow
// costs at most 2^-1074 per operation (covered by an absolute 2^-1060 in the bound), and none
// overflows.
inline bool DoubleDoubleOk(const double* v, int n) {
    for (int i = 0; i < n; ++i) {
        const double m = std::fabs(v[i]);
        if (m != 0.0 && (m < 0x1p-180 || m > 0x1p180)) return false;
    }
    return true;
}

// Shewchuk's insphere determinant of the difference rows (taken as exact doubles), in
// double-double arithmetic: the value with an error about eps^2 times the permanent, where the
// stage-A filter's is 16 eps times it.
DD InSphereDoubleDouble(const Vec3d& ae, const Vec3d& be, const Vec3d& ce, const Vec3d& de) {
    auto minor = [](const Vec3d& u, const Vec3d& v) {
        return DDSub(DDProduct(u.x, v.y), DDProduct(v.x, u.y));
    };
    const DD ab = minor(ae, be), bc = minor(be, ce), cd = minor(ce, de);
    const DD da = minor(de, ae), ac = minor(ae, ce), bd = minor(be, de);
    // abc = aez bc - bez ac + cez ab, ... as in the stage-A filter.
    const DD abc = DDAdd(DDSub(DDScale(bc, ae.z), DDScale(ac, be.z)), DDScale(ab, ce.z));
    const DD bcd = DDAdd(DDSub(DDScale(cd, be.z), DDScale(bd, ce.z)), DDScale(bc, de.z));
    const DD cda = DDAdd(DDAdd(DDScale(da, ce.z), DDScale(ac, de.z)), DDScale(cd, ae.z));
    const DD dab = DDAdd(DDAdd(DDScale(ab, de.z), DDScale(bd, ae.z)), DDScale(da, be.z));
    auto lift = [](const Vec3d& u) {
        return DDAdd(DDAdd(DDProduct(u.x, u.x), DDProduct(u.y, u.y)), DDProduct(u.z, u.z));
    };
    const DD alift = lift(ae), blift = lift(be), clift = lift(ce), dlift = lift(de);
    return DDAdd(DDSub(DDMul(dlift, abc), DDMul(clift, dab)),
                 DDSub(DDMul(blift, cda), DDMul(alift, bcd)));
}

}  // namespace

namespace detail {

// Adaptive in-sphere after a failed stage-A filter, after Shewchuk's insphereadapt ("Adaptive
// precision floating-point arithmetic and fast robust geometric predicates", 1997, section 4.4;
// the constants are his isperrboundB/C and resulterrbound). `permanent` is stage A's.
//   B: D, the determinant of the ROUNDED differences. Shewchuk evaluates it exactly as an
//      expansion; here it is evaluated in double-double arithmetic with a rigorous error bound
//      (InSphereDoubleDouble), which is as decisive for these tests at a fraction of the cost.
//      D differs from the true determinant only through the differences' rounding errors, at
//      most isperrboundB * permanent.
//   C: D plus the first-order terms in those rounding errors (the tails, exact by
//      Two_Diff_Tail), in floating point; what is left is second order, bounded by
//      isperrboundC * permanent + resulterrbound * |D|.
// When the differences are exact, D is the true determinant: its double-double value decides
// unless the determinant is (nearly) zero, and then the exact evaluation runs. Nearly cospherical
// points (surface samples of a sphere, where most differences are exact by Sterbenz' lemma)
// are decided here at a small fraction of the exact expansion's cost.
int InSphereAdapt(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d, const Vec3d& e,
                  double permanent) {
    constexpr double eps = kEps;
    constexpr double kBoundB = (5.0 + 72.0 * eps) * eps;
    constexpr double kBoundC = (71.0 + 1408.0 * eps) * eps * eps;
    constexpr double kResult = (3.0 + 8.0 * eps) * eps;
    // Covers the rounding of the error bounds' own evaluation.
    constexpr double kMargin = 1.0 + 0x1p-40;
    constexpr double kUnderflow = 0x1p-1060;

    const double aex = a.x - e.x, bex = b.x - e.x, cex = c.x - e.x, dex = d.x - e.x;
    const double aey = a.y - e.y, bey = b.y - e.y, cey = c.y - e.y, dey = d.y - e.y;
    const double aez = a.z - e.z, bez = b.z - e.z, cez = c.z - e.z, dez = d.z - e.z;
    const double aext = DiffTail(a.x, e.x, aex), bext = DiffTail(b.x, e.x, bex);
    const double cext = DiffTail(c.x, e.x, cex), dext = DiffTail(d.x, e.x, dex);
    const double aeyt = DiffTail(a.y, e.y, aey), beyt = DiffTail(b.y, e.y, bey);
    const double ceyt = DiffTail(c.y, e.y, cey), deyt = DiffTail(d.y, e.y, dey);
    const double aezt = DiffTail(a.z, e.z, aez), bezt = DiffTail(b.z, e.z, bez);
    const double cezt = DiffTail(c.z, e.z, cez), dezt = DiffTail(d.z, e.z, dez);
    const bool exactDiffs = aext == 0.0 && bext == 0.0 && cext == 0.0 && dext == 0.0 &&
                            aeyt == 0.0 && beyt == 0.0 && ceyt == 0.0 && deyt == 0.0 &&
                            aezt == 0.0 && bezt == 0.0 && cezt == 0.0 && dezt == 0.0;
    const double v[12] = {aex, aey, aez, bex, bey, bez, cex, cey, cez, dex, dey, dez};
    const Vec3d ae(aex, aey, aez), be(bex, bey, bez), ce(cex, cey, cez), de(dex, dey, dez);
    if (exactDiffs) {
        int64_t iv[12];
        // Lattice-like input: the exact 128-bit integer path costs no more than the estimate.
        if (ScaledIntegers(v, 12, 24, iv)) return InSphereIntegers(iv);
    }
    if (!DoubleDoubleOk(v, 12)) return InSphereExact(a, b, c, d, e);

    // Stage B.
    const DD dd = InSphereDoubleDouble(ae, be, ce, de);
    double det = dd.hi + dd.lo;
    const double errDD = dd.err * kMargin + kUnderflow;
    const double bMag = std::fabs(dd.hi) - 2.0 * std::fabs(dd.lo);  // below |hi + lo|
    if (exactDiffs) {
        // D is the exact determinant, and hi + lo within errDD of it.
        if (bMag > errDD) return dd.hi > 0.0 ? -1 : 1;  // Shewchuk's sign; ours is its negation
        const Vec3d* r[4] = {&ae, &be, &ce, &de};
        double fin[1152];
        return -Sign(InSphereOnDiffs(r, fin), fin);
    }
    const double errB = kBoundB * permanent * kMargin + errDD;
    if (bMag > errB) return dd.hi > 0.0 ? -1 : 1;

    // Stage C: first-order corrections from the tails.
    double p1, p0, q1, q0;
    auto minorTop = [&](double ux, double uy, double vx, double vy) {
        TwoProduct(ux, vy, p1, p0);
        TwoProduct(vx, uy, q1, q0);
        return TwoTwoDiffTop(p1, p0, q1, q0);
    };
    const double ab3 = minorTop(aex, aey, bex, bey), bc3 = minorTop(bex, bey, cex, cey);
    const double cd3 = minorTop(cex, cey, dex, dey), da3 = minorTop(dex, dey, aex, aey);
    const double ac3 = minorTop(aex, aey, cex, cey), bd3 = minorTop(bex, bey, dex, dey);
    // Shewchuk's bound with |D| (here bounded by |det| + errDD), plus the error of our D and the
    // low half of the double-double value, which det = fl(hi + lo) = hi drops.
    const double errC = (kBoundC * permanent + kResult * (std::fabs(det) + errDD)) * kMargin +
                        errDD + std::fabs(dd.lo);
    const double abeps = (aex * beyt + bey * aext) - (aey * bext + bex * aeyt);
    const double bceps = (bex * ceyt + cey * bext) - (bey * cext + cex * beyt);
    const double cdeps = (cex * deyt + dey * cext) - (cey * dext + dex * ceyt);
    const double daeps = (dex * aeyt + aey * dext) - (dey * aext + aex * deyt);
    const double aceps = (aex * ceyt + cey * aext) - (aey * cext + cex * aeyt);
    const double bdeps = (bex * deyt + dey * bext) - (bey * dext + dex * beyt);
    det +=
        (((bex * bex + bey * bey + bez * bez) *
              ((cez * daeps + dez * aceps + aez * cdeps) + (cezt * da3 + dezt * ac3 + aezt * cd3)) +
          (dex * dex + dey * dey + dez * dez) * ((aez * bceps - bez * aceps + cez * abeps) +
                                                 (aezt * bc3 - bezt * ac3 + cezt * ab3))) -
         ((aex * aex + aey * aey + aez * aez) *
              ((bez * cdeps - cez * bdeps + dez * bceps) + (bezt * cd3 - cezt * bd3 + dezt * bc3)) +
          (cex * cex + cey * cey + cez * cez) * ((dez * abeps + aez * bdeps + bez * daeps) +
                                                 (dezt * ab3 + aezt * bd3 + bezt * da3)))) +
        2.0 * (((bex * bext + bey * beyt + bez * bezt) * (cez * da3 + dez * ac3 + aez * cd3) +
                (dex * dext + dey * deyt + dez * dezt) * (aez * bc3 - bez * ac3 + cez * ab3)) -
               ((aex * aext + aey * aeyt + aez * aezt) * (bez * cd3 - cez * bd3 + dez * bc3) +
                (cex * cext + cey * ceyt + cez * cezt) * (dez * ab3 + aez * bd3 + bez * da3)));
    if (det > errC) return -1;
    if (-det > errC) return 1;
    return InSphereExact(a, b, c, d, e);
}

}  // namespace detail

int Orient3D(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d) {
    return detail::Orient3DFiltered(a, b, c, d);
}

int InSphere(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d, const Vec3d& e) {
    return detail::InSphereFiltered(a, b, c, d, e);
}

int InSphereAdaptive(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d,
                     const Vec3d& e) {
    double permanent;
    (void)detail::InSphereStageA(a, b, c, d, e, permanent);
    return detail::InSphereAdapt(a, b, c, d, e, permanent);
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
