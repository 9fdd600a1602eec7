/*---------------------------------------------------------------------------*\
  chainCore: Chain
\*---------------------------------------------------------------------------*/

#include "Chain.H"
#include <cmath>

namespace chainCore
{

namespace
{

// Per-segment scratch vectors: on the stack for chains of up to Small
// segments (no allocation, no thread-local lookup), else on the heap
template<int Small>
class SegmentScratch
{
    Vec3 buf_[Small];
    std::vector<Vec3> heap_;
    Vec3* p_;

public:

    explicit SegmentScratch(int n)
    :
        p_(buf_)
    {
        if (n > Small)
        {
            heap_.resize(n);
            p_ = heap_.data();
        }
    }

    Vec3* data() { return p_; }
};

} // namespace

Chain::Chain
(
    Dimension dim,
    const std::vector<SegmentProperties>& segments,
    RootCondition root
)
{
    remake(dim, segments.data(), int(segments.size()), root);
}


void Chain::remake(Dimension dim, const SegmentProperties* s, const int n, RootCondition root)
{
    if (n < 1)
    {
        throw InputError("a chain needs at least 1 segment");
    }
    dim_ = dim;
    root_ = root;
    seg_.assign(s, s + n);
    const int N = nSegments();
    joints_.assign(std::max(N - 1, 0), JointProperties());
    rootSpring_ = JointProperties();
    rootDirection_ = Vec3::UnitX();
    rigid_ = false;
    nT_ = (root_ == RootCondition::free) ? int(dim_) : 0;
    nR_ = (dim_ == Dimension::two) ? 1 : 3;
    resize();
    mass_ = 0;
    for (const auto& sg : seg_) mass_ += sg.mass();
    leverCoefficients();

    // (M^-1 is formed anew before it is read, every entry written first)
    minvValid_ = false;
    xb_.setZero();
    r0_.setZero();
    q_.assign(N, Quat::Identity());
    b_.assign(N, Vec3::Zero());
    t_.assign(N, Vec3::UnitX());
    c_.assign(N, Vec3::Zero());
    Fext_.assign(N, Vec3::Zero());
    Text_.assign(N, Vec3::Zero());
    Fcon_.assign(N, Vec3::Zero());
    Tcon_.assign(N, Vec3::Zero());
    updateKinematics();
}


void Chain::resize()
{
    const int N = nSegments();
    nDofs_ = nT_ + nR_*(rigid_ ? 1 : N);
    u_ = VecX::Zero(nDofs_);
    a_ = VecX::Zero(nDofs_);
    L_ = MatX::Zero(nDofs_, nDofs_);
}


void Chain::setRigid(bool rigid)
{
    if (rigid == rigid_) return;
    rigid_ = rigid;
    resize();
}


Chain Chain::uniform
(
    Dimension dim, int nSegments, const SegmentProperties& seg,
    RootCondition root
)
{
    if (nSegments < 1)
    {
        throw InputError("a chain needs at least 1 segment (N >= 1)");
    }
    return Chain(dim, std::vector<SegmentProperties>(nSegments, seg), root);
}


void Chain::check() const
{
    for (const auto& s : seg_) s.check();
    for (const auto& j : joints_)
    {
        if (!(j.stiffness >= 0)) throw InputError("joint stiffness must be >= 0");
        if (!(j.damping >= 0)) throw InputError("joint damping must be >= 0");
    }
    if (!(rootSpring_.stiffness >= 0) || !(rootSpring_.damping >= 0))
    {
        throw InputError("root spring stiffness and damping must be >= 0");
    }
}


// * * * * * * * * * * * * * * * Configuration  * * * * * * * * * * * * * * //

void Chain::setStraight(const Vec3& start, const Vec3& axis)
{
    setAxes(start, std::vector<Vec3>(nSegments(), axis));
}


void Chain::setAxes(const Vec3& start, const std::vector<Vec3>& axes)
{
    if (int(axes.size()) != nSegments())
    {
        throw InputError("setAxes: one axis per segment expected");
    }
    std::vector<Quat> q(axes.size());
    for (size_t i = 0; i < axes.size(); ++i)
    {
        Vec3 t = axes[i];
        if (dim_ == Dimension::two) t.z() = 0;
        const double n = t.norm();
        if (!(n > 0)) throw InputError("setAxes: zero or invalid axis");
        t /= n;
        if (dim_ == Dimension::two)
        {
            q[i] = Quat(Eigen::AngleAxisd(std::atan2(t.y(), t.x()), Vec3::UnitZ()));
        }
        else
        {
            q[i] = Quat::FromTwoVectors(Vec3::UnitX(), t);
        }
    }
    setConfiguration(start, q);
}


void Chain::setConfiguration(const Vec3& start, const std::vector<Quat>& q)
{
    setConfiguration(start, q.data(), int(q.size()));
}


void Chain::setConfiguration(const Vec3& start, const Quat* q, const int n)
{
    if (n != nSegments())
    {
        throw InputError("setConfiguration: one quaternion per segment expected");
    }
    q_.assign(q, q + n);
    for (auto& qi : q_) qi.normalize();
    // place the base so that the first end lands on start
    xb_ = start;
    updateKinematics();
    xb_ += start - r0_;
    updateKinematics();
}


void Chain::setRigidVelocity(const Vec3& v, const Vec3& omega)
{
    Vec3 w = omega;
    Vec3 vv = v;
    if (dim_ == Dimension::two) { w.x() = w.y() = 0; vv.z() = 0; }
    // the base of a free chain is its mass centre
    for (int k = 0; k < nT_; ++k) u_(k) = vv(k);
    for (int j = 0; j < nSegments(); ++j)
    {
        if (nR_ == 1) u_(rotCol(j)) = w.z();
        else u_.segment<3>(rotCol(j)) = w;
    }
}


void Chain::setSpeeds(const VecX& u)
{
    setSpeeds(u.data(), int(u.size()));
}


void Chain::setSpeeds(const double* u, const int n)
{
    if (n != nDofs_) throw InputError("setSpeeds: wrong size");
    std::copy(u, u + n, u_.data());
}


void Chain::setJoint(int j, const JointProperties& jp)
{
    joints_.at(j) = jp;
}


void Chain::setAllJoints(const JointProperties& jp)
{
    for (auto& j : joints_) j = jp;
}


void Chain::setRootSpring(const JointProperties& jp, const Vec3& direction)
{
    rootSpring_ = jp;
    rootDirection_ = direction.normalized();
}


// * * * * * * * * * * * * * * * * Kinematics * * * * * * * * * * * * * * * //

void Chain::updateKinematics()
{
    const int N = nSegments();
    Vec3 s = Vec3::Zero();
    Vec3 xm = Vec3::Zero();
    for (int i = 0; i < N; ++i)
    {
        t_[i] = q_[i]*Vec3::UnitX();
        if (dim_ == Dimension::two) t_[i].z() = 0;
        c_[i] = s + 0.5*seg_[i].length*t_[i];
        s += seg_[i].length*t_[i];
        xm += seg_[i].mass()*c_[i];
    }
    if (root_ == RootCondition::free)
    {
        // base = mass centre: r0 = x_cm - (mass centre relative to r0), and
        // b_j = (L_j t_j/m)(sum_{k>j} m_k + m_j/2)
        r0_ = xb_ - xm/mass_;
        double beyond = mass_;
        for (int j = 0; j < N; ++j)
        {
            const double mj = seg_[j].mass();
            beyond -= mj;
            b_[j] = seg_[j].length*t_[j]*(beyond + 0.5*mj)/mass_;
        }
    }
    else
    {
        r0_ = xb_;
        for (auto& b : b_) b.setZero();
    }
    for (int i = 0; i < N; ++i) c_[i] += r0_;
}


Vec3 Chain::v0() const
{
    Vec3 v = Vec3::Zero();
    for (int k = 0; k < nT_; ++k) v(k) = u_(k);
    return v;
}


Vec3 Chain::omegaFromSpeeds(const VecX& u, int j) const
{
    if (nR_ == 1) return Vec3(0, 0, u(rotCol(j)));
    return u.segment<3>(rotCol(j));
}


Vec3 Chain::omega(int i) const
{
    return omegaOf(i);
}


Vec3 Chain::lever(int i, int j, const Vec3& p) const
{
    if (j < i) return seg_[j].length*t_[j] - b_[j];
    if (j == i) return p - segmentStart(i) - b_[j];
    return -b_[j];
}


Vec3 Chain::pointVelocity(int i, const Vec3& p) const
{
    Vec3 v = v0();
    const int jEnd = (root_ == RootCondition::free) ? nSegments() : i + 1;
    for (int j = 0; j < jEnd; ++j)
    {
        v += omegaOf(j).cross(lever(i, j, p));
    }
    return v;
}


void Chain::segmentVelocities(Vec3* v, Vec3* w) const
{
    // pointVelocity's sum over the segments j, split: segments before i
    // reach it through their whole length (L_j t_j - b_j), segment i
    // through p - start_i - b_i, the segments after (free root only)
    // through -b_j
    const int N = nSegments();
    const bool free = (root_ == RootCondition::free);
    Vec3 after = Vec3::Zero();          // sum over j of w_j x (-b_j), free root
    for (int j = 0; j < N; ++j)
    {
        w[j] = omegaOf(j);
        if (free) after -= w[j].cross(b_[j]);
    }
    Vec3 before = v0();                 // v0 + sum over j < i of w_j x L_j t_j
    Vec3 upTo = Vec3::Zero();           // sum over j <= i of w_j x (-b_j)
    for (int i = 0; i < N; ++i)
    {
        upTo -= w[i].cross(b_[i]);
        v[i] = before + (free ? after : upTo)
             + w[i].cross(c_[i] - segmentStart(i));
        before += w[i].cross(seg_[i].length*t_[i]);
    }
}


Vec3 Chain::velocity(int i) const
{
    return pointVelocity(i, c_[i]);
}


Vec3 Chain::massCentre() const
{
    Vec3 x = Vec3::Zero();
    for (int i = 0; i < nSegments(); ++i) x += seg_[i].mass()*c_[i];
    return x/mass_;
}


double Chain::extent(const Vec3& xm) const
{
    double e = 0;
    for (int i = 0; i < nSegments(); ++i)
    {
        e = std::max(e, std::max((segmentStart(i) - xm).norm(), (segmentEnd(i) - xm).norm()));
    }
    return e;
}


double Chain::jointError() const
{
    double e = 0;
    for (int i = 0; i + 1 < nSegments(); ++i)
    {
        e = std::max
        (
            e, (segmentEnd(i) - segmentStart(i + 1)).norm()/seg_[i].length
        );
    }
    return e;
}


bool Chain::planeContactRows(int i, const Vec3& p, const Vec3& n, double* J) const
{
    if ((nT_ != 2 && nT_ != 0) || nR_ != 1 || rigid_) return false;
    // R^T G: row k of R^T is (n_x, n_y, 0) or (-n_y, n_x, 0); G's
    // translation columns are the unit vectors, segment j's rotation
    // column (-a_y, a_x, 0) for its lever a (none beyond jEnd). Each entry
    // as fillContactRows forms it, R_k0 G_0j + R_k1 G_1j + R_k2 G_2j, its
    // zero terms left out (x + 0 = x)
    const double r[2][2] = {{n.x(), n.y()}, {-n.y(), n.x()}};
    for (int k = 0; k < 2 && nT_ == 2; ++k)
    {
        J[k] = r[k][0];             // G_00 = 1, G_10 = 0
        J[k + 2] = r[k][1];         // G_01 = 0, G_11 = 1
    }
    const int N = nSegments();
    const int jEnd = (root_ == RootCondition::free) ? N : i + 1;
    for (int j = 0; j < N; ++j)
    {
        double* Jc = J + 2*rotCol(j);
        if (j >= jEnd)
        {
            Jc[0] = 0; Jc[1] = 0;
            continue;
        }
        const Vec3 a = lever(i, j, p);
        const double gx = -a.y(), gy = a.x();
        for (int k = 0; k < 2; ++k) Jc[k] = r[k][0]*gx + r[k][1]*gy;
    }
    return true;
}


void Chain::pointJacobian(int i, const Vec3& p, Mat3X& G) const
{
    G.setZero(3, nDofs_);
    for (int k = 0; k < nT_; ++k) G(k, k) = 1;
    const int jEnd = (root_ == RootCondition::free) ? nSegments() : i + 1;
    for (int j = 0; j < jEnd; ++j)
    {
        const Vec3 a = lever(i, j, p);
        if (nR_ == 1)
        {
            G(0, rotCol(j)) -= a.y();
            G(1, rotCol(j)) += a.x();
        }
        else
        {
            G.block<3, 3>(0, rotCol(j)) -= skew(a);
        }
    }
}


// * * * * * * * * * * * * * * * * * Dynamics * * * * * * * * * * * * * * * //

namespace
{
    // Cholesky factor M = L L^T of a small SPD matrix (column major,
    // n x n; the lower triangle of L is written, the rest is left; the
    // diagonal holds 1/L_jj, so that the solves only multiply). Templated
    // on the size for the sizes chains have (unrolled), with a run-time
    // size otherwise.
    template<int N>
    inline void choleskyFactorT(const double* A, double* L, const int nRun)
    {
        const int n = (N > 0) ? N : nRun;
        for (int j = 0; j < n; ++j)
        {
            double d = A[j + n*j];
            for (int k = 0; k < j; ++k) d -= L[j + n*k]*L[j + n*k];
            // a singular mass matrix would mean a segment without mass or
            // inertia, which Chain::check() rejects; keep the result finite
            d = (d > 0) ? std::sqrt(d) : 1e-300;
            const double inv = 1/d;
            L[j + n*j] = inv;
            for (int i = j + 1; i < n; ++i)
            {
                double s = A[i + n*j];
                for (int k = 0; k < j; ++k) s -= L[i + n*k]*L[j + n*k];
                L[i + n*j] = s*inv;
            }
        }
    }

    // x <- (L L^T)^-1 x
    template<int N>
    inline void choleskySolveT(const double* L, const int nRun, double* x)
    {
        const int n = (N > 0) ? N : nRun;
        for (int i = 0; i < n; ++i)
        {
            double s = x[i];
            for (int k = 0; k < i; ++k) s -= L[i + n*k]*x[k];
            x[i] = s*L[i + n*i];
        }
        for (int i = n - 1; i >= 0; --i)
        {
            double s = x[i];
            for (int k = i + 1; k < n; ++k) s -= L[k + n*i]*x[k];
            x[i] = s*L[i + n*i];
        }
    }

    // M^-1 = L^-T L^-1 from the factor: X = L^-1 (lower triangular, by
    // forward substitution on the unit columns), then the lower triangle
    // of X^T X, mirrored: n^3/3 multiplications, against n^3 for n solves
    // (a 3D chain of 3 segments, n = 12: 576 against 1,728, and the
    // columns independent of each other). In place, no scratch: X in
    // Minv's lower triangle; entry (a, b), a >= b, of X^T X reads column
    // a's and b's entries from row a down, which the columns before b and
    // the rows above a in column b, where the products go, do not hold
    template<int N>
    inline void choleskyInverseT(const double* L, const int nRun, double* Minv)
    {
        const int n = (N > 0) ? N : nRun;
        for (int c = 0; c < n; ++c)
        {
            double* x = Minv + n*c;
            x[c] = L[c + n*c];
            for (int i = c + 1; i < n; ++i)
            {
                double s = 0;
                for (int k = c; k < i; ++k) s -= L[i + n*k]*x[k];
                x[i] = s*L[i + n*i];
            }
        }
        for (int b = 0; b < n; ++b)
        {
            const double* xb = Minv + n*b;
            for (int a = b; a < n; ++a)
            {
                const double* xa = Minv + n*a;
                double s = 0;
                for (int i = a; i < n; ++i) s += xa[i]*xb[i];
                Minv[a + n*b] = s;
                Minv[b + n*a] = s;
            }
        }
    }

    // the sizes of chains of up to 4 segments (2D: 2 + N, 3D: 3 + 3N;
    // rooted and rigid chains fewer), run-time size otherwise
    #define CHAIN_CORE_SIZES(F, ...) \
        switch (n) \
        { \
            case 1: F<1>(__VA_ARGS__); break; \
            case 2: F<2>(__VA_ARGS__); break; \
            case 3: F<3>(__VA_ARGS__); break; \
            case 4: F<4>(__VA_ARGS__); break; \
            case 5: F<5>(__VA_ARGS__); break; \
            case 6: F<6>(__VA_ARGS__); break; \
            case 9: F<9>(__VA_ARGS__); break; \
            case 12: F<12>(__VA_ARGS__); break; \
            case 15: F<15>(__VA_ARGS__); break; \
            default: F<0>(__VA_ARGS__); break; \
        }

    void choleskyFactor(const double* A, double* L, const int n)
    {
        CHAIN_CORE_SIZES(choleskyFactorT, A, L, n)
    }

    void choleskySolve(const double* L, const int n, double* x)
    {
        CHAIN_CORE_SIZES(choleskySolveT, L, n, x)
    }

    void choleskyInverse(const double* L, const int n, double* Minv)
    {
        CHAIN_CORE_SIZES(choleskyInverseT, L, n, Minv)
    }

    #undef CHAIN_CORE_SIZES
}


void Chain::formInverseMass() const
{
    Minv_.resize(nDofs_, nDofs_);
    choleskyInverse(L_.data(), nDofs_, Minv_.data());
    minvValid_ = true;
}


void Chain::solveMass(double* x) const
{
    choleskySolve(L_.data(), nDofs_, x);
}


void Chain::leverCoefficients()
{
    // the centre lever of omega_j in segment i's centre velocity is
    // a_ij = alpha_ij t_j: L_j t_j (j < i), L_i t_i/2
    // (j = i), none (j > i) from the first end, less a free chain's
    // mass-centre lever b_j = L_j t_j (m_beyond_j + m_j/2)/m
    const int N = nSegments();
    const bool free = (root_ == RootCondition::free);
    alpha_.assign(N*N, 0.0);
    double beyond = mass_;
    for (int j = 0; j < N; ++j)
    {
        const double mj = seg_[j].mass();
        beyond -= mj;
        const double b = free ? (beyond + 0.5*mj)/mass_ : 0.0;
        for (int i = 0; i < N; ++i)
        {
            const double f = (j < i) ? 1.0 : (j == i) ? 0.5 : 0.0;
            alpha_[i*N + j] = seg_[j].length*(f - b);
        }
    }
    C_.assign(N*N, 0.0);
    beta_.assign(N, 0.0);
    for (int i = 0; i < N; ++i)
    {
        const double m = seg_[i].mass();
        for (int j = 0; j < N; ++j)
        {
            const double aij = alpha_[i*N + j];
            beta_[j] += m*aij;
            for (int k = 0; k < N; ++k) C_[j*N + k] += m*aij*alpha_[i*N + k];
        }
    }
}


void Chain::updateMass()
{
    // M = sum_i m_i Gc_i^T Gc_i + rotational inertia. Gc_i's rotation
    // column j is -skew(a_ij), a_ij = alpha_ij t_j, so the lever sums are
    // constants times the axes: the rotation block (j, k) is
    // C_jk [(t_j . t_k) 1 - t_k t_j^T] (in the plane C_jk t_j . t_k) and
    // the translation-rotation block -beta_j skew(t_j) (zero up to
    // rounding for a free chain's mass-centre base); no Jacobian formed
    const int N = nSegments();
    const int n = nDofs_;
    // assembled into L_ and factored there in place (the factor of a
    // column is taken from the column's own entries only)
    double* M = L_.data();
    std::fill(M, M + n*n, 0.0);
    for (int k = 0; k < nT_; ++k) M[k + n*k] = mass_;
    const double* C = C_.data();
    if (nR_ == 1)
    {
        for (int j = 0; j < N; ++j)
        {
            const int cj = rotCol(j);
            M[cj + n*cj] += seg_[j].inertiaTransverse();
            if (nT_ == 2)
            {
                const double by = beta_[j]*t_[j].y(), bx = beta_[j]*t_[j].x();
                M[0 + n*cj] -= by; M[cj + n*0] -= by;
                M[1 + n*cj] += bx; M[cj + n*1] += bx;
            }
            for (int k = 0; k < N; ++k)
            {
                M[cj + n*rotCol(k)] += C[j*N + k]*t_[j].dot(t_[k]);
            }
        }
    }
    else
    {
        for (int j = 0; j < N; ++j)
        {
            const int cj = rotCol(j);
            const Vec3& tj = t_[j];
            const double It = seg_[j].inertiaTransverse();
            const double Ia = seg_[j].inertiaAxial();
            for (int r = 0; r < 3; ++r)
            {
                for (int s = 0; s < 3; ++s)
                {
                    M[cj + r + n*(cj + s)] += (Ia - It)*tj(r)*tj(s) + ((r == s) ? It : 0.0);
                }
            }
            if (nT_ == 3)
            {
                const Vec3 ma = beta_[j]*tj;
                // -skew(ma) at (v, w_j) and its transpose at (w_j, v)
                const double S[3][3] =
                    {{0, ma.z(), -ma.y()}, {-ma.z(), 0, ma.x()}, {ma.y(), -ma.x(), 0}};
                for (int r = 0; r < 3; ++r)
                {
                    for (int s = 0; s < 3; ++s)
                    {
                        M[r + n*(cj + s)] += S[r][s];
                        M[cj + s + n*r] += S[r][s];
                    }
                }
            }
            for (int k = 0; k < N; ++k)
            {
                const double c = C[j*N + k];
                const Vec3& tk = t_[k];
                const double d = c*tj.dot(tk);
                const int ck = rotCol(k);
                for (int r = 0; r < 3; ++r)
                {
                    for (int s = 0; s < 3; ++s)
                    {
                        M[cj + r + n*(ck + s)] += ((r == s) ? d : 0.0) - c*tk(r)*tj(s);
                    }
                }
            }
        }
    }
    choleskyFactor(M, M, n);
    minvValid_ = false;
}


void Chain::addSpringTorques(Vec3* T) const
{
    auto bend = [this](const Vec3& ta, const Vec3& tb, Vec3& axis) -> double
    {
        const Vec3 cr = ta.cross(tb);
        const double s = cr.norm();
        const double c = ta.dot(tb);
        if (dim_ == Dimension::two)
        {
            axis = Vec3::UnitZ();
            return std::atan2(cr.z(), c);
        }
        if (s < 1e-300) { axis.setZero(); return (c > 0) ? 0 : pi; }
        axis = cr/s;
        return std::atan2(s, c);
    };

    Vec3 n;
    for (int j = 0; j + 1 < nSegments(); ++j)
    {
        const JointProperties& jp = joints_[j];
        if (jp.stiffness == 0 && jp.damping == 0) continue;
        const double th = bend(t_[j], t_[j + 1], n);
        // damping acts on the bending angle only, about the bending normal,
        // which is perpendicular to both axes: it never drives the twist
        // about a segment's own axis (axial inertia m d^2/8, no spring)
        Vec3 dw = omegaOf(j + 1) - omegaOf(j);
        if (dim_ == Dimension::three)
        {
            if (n.squaredNorm() > 0 && std::abs(th) > 1e-8) dw = dw.dot(n)*n;
            else dw -= dw.dot(t_[j])*t_[j];
        }
        const Vec3 tau = -jp.stiffness*th*n - jp.damping*dw;
        T[j + 1] += tau;
        T[j] -= tau;
    }
    if (root_ == RootCondition::clamped)
    {
        const double th = bend(rootDirection_, t_[0], n);
        Vec3 w0 = omegaOf(0);
        if (dim_ == Dimension::three) w0 -= w0.dot(t_[0])*t_[0];
        T[0] += -rootSpring_.stiffness*th*n - rootSpring_.damping*w0;
    }
}


void Chain::computeAcceleration(const Vec3& g)
{
    updateMass();
    recomputeAcceleration(g);
}


void Chain::recomputeAcceleration(const Vec3& g)
{
    // Q = sum_i Gc_i^T F_i + torques, F_i = Fext_i + Fcon_i + m_i (g - ab_i)
    // with the centripetal acceleration ab_i = sum_k alpha_ik c_k of the
    // centre, c_k = w_k x (w_k x t_k) (in the plane -w_k^2 t_k): on the
    // translation sum_i F_i, on rotation j a_ij x F_i summed,
    // t_j x (sum_i alpha_ij (Fext_i + Fcon_i) + beta_j g - sum_k C_jk c_k)
    const int N = nSegments();
    SegmentScratch<3*maxLevers_> scratch(3*N);
    Vec3* T = scratch.data();
    Vec3* cen = T + N;
    Vec3* Fl = T + 2*N;
    for (int i = 0; i < N; ++i) T[i] = Text_[i] + Tcon_[i];
    addSpringTorques(T);

    // the generalized forces Q are summed into a_, then solved in place
    a_.setZero();
    double* Q = a_.data();
    Vec3 Fsum = mass_*g;
    for (int k = 0; k < N; ++k)
    {
        const Vec3 w = omegaOf(k);
        if (nR_ == 1) cen[k] = -(w.z()*w.z())*t_[k];
        else cen[k] = w.cross(w.cross(t_[k]));
        Fl[k] = Fext_[k] + Fcon_[k];
        Fsum += Fl[k] - beta_[k]*cen[k];
    }
    for (int k = 0; k < nT_; ++k) Q[k] += Fsum(k);
    const double* A = alpha_.data();
    const double* C = C_.data();
    for (int j = 0; j < N; ++j)
    {
        Vec3 F = beta_[j]*g;
        for (int i = 0; i < N; ++i)
        {
            F += A[i*N + j]*Fl[i] - C[j*N + i]*cen[i];
        }
        const Vec3& t = t_[j];
        const int cj = rotCol(j);
        if (nR_ == 1)
        {
            Q[cj] += t.x()*F.y() - t.y()*F.x() + T[j].z();
        }
        else
        {
            const Vec3 w = omegaOf(j);
            const double It = seg_[j].inertiaTransverse();
            const double Ia = seg_[j].inertiaAxial();
            const Vec3 Iw = It*w + (Ia - It)*t.dot(w)*t;
            a_.segment<3>(cj) += t.cross(F) + T[j] - w.cross(Iw);
        }
    }
    solveMass(a_.data());
}


void Chain::drift(double h)
{
    for (int k = 0; k < nT_; ++k) xb_(k) += h*u_(k);
    for (int i = 0; i < nSegments(); ++i)
    {
        const Vec3 w = omegaOf(i);
        const double wn = w.norm();
        if (wn*h > 0)
        {
            q_[i] = Quat(Eigen::AngleAxisd(wn*h, w/wn))*q_[i];
            q_[i].normalize();
        }
    }
    updateKinematics();
}


double Chain::kineticEnergy() const
{
    // 1/2 u^T L L^T u = 1/2 |L^T u|^2 (L's diagonal is stored inverted)
    const int n = nDofs_;
    const double* L = L_.data();
    double E = 0;
    for (int j = 0; j < n; ++j)
    {
        double y = u_(j)/L[j + n*j];
        for (int i = j + 1; i < n; ++i) y += L[i + n*j]*u_(i);
        E += y*y;
    }
    return 0.5*E;
}


double Chain::jointAngle(int j) const
{
    return std::atan2(t_[j].cross(t_[j + 1]).norm(), t_[j].dot(t_[j + 1]));
}


double Chain::potentialEnergy(const Vec3& g) const
{
    double V = 0;
    for (int i = 0; i < nSegments(); ++i) V -= seg_[i].mass()*g.dot(c_[i]);
    for (int j = 0; j + 1 < nSegments(); ++j)
    {
        const double th = jointAngle(j);
        V += 0.5*joints_[j].stiffness*th*th;
    }
    if (root_ == RootCondition::clamped)
    {
        const double th =
            std::atan2(rootDirection_.cross(t_[0]).norm(), rootDirection_.dot(t_[0]));
        V += 0.5*rootSpring_.stiffness*th*th;
    }
    return V;
}


Vec3 Chain::linearMomentum() const
{
    Vec3 p = Vec3::Zero();
    for (int i = 0; i < nSegments(); ++i) p += seg_[i].mass()*velocity(i);
    return p;
}


Vec3 Chain::angularMomentum(const Vec3& about) const
{
    Vec3 L = Vec3::Zero();
    for (int i = 0; i < nSegments(); ++i)
    {
        const double It = seg_[i].inertiaTransverse();
        const double Ia = seg_[i].inertiaAxial();
        const Vec3 w = omegaOf(i);
        Vec3 Iw = It*w;
        if (nR_ == 3) Iw += (Ia - It)*t_[i].dot(w)*t_[i];
        L += seg_[i].mass()*(c_[i] - about).cross(velocity(i)) + Iw;
    }
    return L;
}


double Chain::springRate() const
{
    double r = 0;
    auto rate = [&r](const JointProperties& jp, double I)
    {
        r = std::max(r, std::sqrt(jp.stiffness/I));
        r = std::max(r, jp.damping/I);
    };
    for (int j = 0; j + 1 < nSegments(); ++j)
    {
        rate
        (
            joints_[j],
            std::min(seg_[j].inertiaTransverse(), seg_[j + 1].inertiaTransverse())
        );
    }
    if (root_ == RootCondition::clamped)
    {
        rate(rootSpring_, seg_[0].inertiaTransverse());
    }
    return r;
}

// * * * * * * * * * * * * * * * * Exchange * * * * * * * * * * * * * * * * //

namespace
{
    void put(std::vector<double>& o, const Vec3& v)
    {
        o.push_back(v.x()); o.push_back(v.y()); o.push_back(v.z());
    }
    Vec3 getVec(const double*& p)
    {
        const Vec3 v(p[0], p[1], p[2]);
        p += 3;
        return v;
    }
}


double Chain::maxPointSpeed() const
{
    // the centre of segment i moves at v_b + sum_j alpha_ij w_j x t_j
    const int N = nSegments();
    const Vec3 vb = v0();
    SegmentScratch<2*maxLevers_> scratch(2*N);
    Vec3* w = scratch.data();
    Vec3* wt = w + N;
    for (int j = 0; j < N; ++j)
    {
        w[j] = omegaOf(j);
        wt[j] = w[j].cross(t_[j]);
    }
    const double* A = alpha_.data();
    double v = 0;
    for (int i = 0; i < N; ++i)
    {
        Vec3 vc = vb;
        for (int j = 0; j < N; ++j) vc += A[i*N + j]*wt[j];
        const double vi = vc.norm() + w[i].norm()*0.5*seg_[i].length;
        if (!std::isfinite(vi)) return vi;
        v = std::max(v, vi);
    }
    return v;
}


void Chain::pack(std::vector<double>& out) const
{
    out.push_back(double(int(dim_)));
    out.push_back(double(int(root_)));
    out.push_back(double(nSegments()));
    out.push_back(rigid_ ? 1.0 : 0.0);
    for (const SegmentProperties& s : seg_)
    {
        out.push_back(s.length); out.push_back(s.diameter); out.push_back(s.density);
    }
    for (const JointProperties& j : joints_)
    {
        out.push_back(j.stiffness); out.push_back(j.damping);
    }
    out.push_back(rootSpring_.stiffness);
    out.push_back(rootSpring_.damping);
    put(out, rootDirection_);
    packState(out);
}


Chain Chain::unpack(const double*& p)
{
    const Dimension dim = Dimension(int(p[0]));
    const RootCondition root = RootCondition(int(p[1]));
    const int N = int(p[2]);
    const bool rigid = p[3] != 0;
    p += 4;
    std::vector<SegmentProperties> segs(N);
    for (SegmentProperties& s : segs)
    {
        s.length = p[0]; s.diameter = p[1]; s.density = p[2];
        p += 3;
    }
    Chain c(dim, segs, root);
    for (JointProperties& j : c.joints_)
    {
        j.stiffness = p[0]; j.damping = p[1];
        p += 2;
    }
    c.rootSpring_.stiffness = p[0];
    c.rootSpring_.damping = p[1];
    p += 2;
    c.rootDirection_ = getVec(p);
    c.setRigid(rigid);
    c.unpackState(p);
    return c;
}


void Chain::packState(std::vector<double>& out) const
{
    // the motion, the loads, the contact forces
    packMotion(out);
    packLoads(out);
    for (const auto* L : {&Fcon_, &Tcon_})
    {
        for (const Vec3& v : *L) put(out, v);
    }
}


void Chain::packMotion(std::vector<double>& out) const
{
    put(out, xb_);
    for (const Quat& q : q_)
    {
        out.push_back(q.w()); out.push_back(q.x()); out.push_back(q.y()); out.push_back(q.z());
    }
    out.insert(out.end(), u_.data(), u_.data() + u_.size());
    out.insert(out.end(), a_.data(), a_.data() + a_.size());
}


void Chain::readMotion(const double*& p)
{
    xb_ = getVec(p);
    for (Quat& q : q_)
    {
        q = Quat(p[0], p[1], p[2], p[3]);
        p += 4;
    }
    std::copy(p, p + nDofs_, u_.data()); p += nDofs_;
    std::copy(p, p + nDofs_, a_.data()); p += nDofs_;
}


void Chain::unpackMotion(const double*& p)
{
    readMotion(p);
    updateKinematics();
    updateMass();
}


void Chain::packLoads(std::vector<double>& out) const
{
    for (const auto* L : {&Fext_, &Text_})
    {
        for (const Vec3& v : *L) put(out, v);
    }
}


void Chain::unpackLoads(const double*& p)
{
    for (auto* L : {&Fext_, &Text_})
    {
        for (Vec3& v : *L) v = getVec(p);
    }
}


void Chain::unpackState(const double*& p)
{
    // as packState wrote it
    readMotion(p);
    unpackLoads(p);
    for (auto* L : {&Fcon_, &Tcon_})
    {
        for (Vec3& v : *L) v = getVec(p);
    }
    updateKinematics();
    updateMass();
}

} // namespace chainCore
