/*---------------------------------------------------------------------------*\
  chainCore

Class
    chainCore::Chain

Description
    One flexible fibre: a chain of N rigid slender segments joined end to end
    by ball-and-socket joints (pin joints in 2D).

    Joints are held exactly by using reduced (minimal) coordinates: the
    configuration is the position r0 of the chain's first end plus one unit
    quaternion per segment; segment i starts at
        s_i = r0 + sum_{j<i} L_j t_j,   t_j = q_j e_x,
    so the joint condition end_i == start_{i+1} is an identity, not a
    constraint to be solved or projected (no drift, no Baumgarte terms).
    The generalized speeds are u = (v, omega_0, ..., omega_{N-1}): the
    velocity of the base and the segments' angular velocities (world
    frame). The base of a free chain is its mass centre, which makes M
    block-diagonal in translation, so that free flight conserves linear
    momentum exactly; a rooted chain's base is its root.
    This is Lagrange's equation for the holonomic multibody system written in
    independent coordinates (Kane's form):
        M(q) du/dt = Q(q, u),
        M = sum_i [ m_i Gc_i^T Gc_i + Bw_i^T I_i Bw_i ],
        Q = sum_i [ Gc_i^T (F_i - m_i a_i^b) + Bw_i^T (T_i - w_i x I_i w_i) ],
    with Gc_i = d(c_i')/du the centre-velocity Jacobian and a_i^b the
    velocity-dependent (centripetal) part of the centre acceleration.
    A multiplier formulation would need 3(N-1) constraint rows, their
    stabilisation and a projection step; the reduced form needs none and its
    mass matrix is only (3+3N) square (2+N in 2D). The price, a dense M per
    chain, is small for the few segments a fibre has.

    In 2D the chain moves in the plane z = const: v0 has 2 components and
    each segment rotates about z only (1 component).

    Root conditions: free; pinned (r0 fixed in space, a pin/ball joint to
    the world); clamped (pinned plus a rotational spring to a reference
    direction, for cantilevers).

    Joint bending springs and dampers (optional, per joint) act on the
    angle between adjacent axes; with all stiffnesses zero the fibre is
    freely jointed; setRigid(true) is the rigid limit: the joints lock and
    the fibre moves as one rigid body of its current shape.

\*---------------------------------------------------------------------------*/
#ifndef chainCore_Chain_H
#define chainCore_Chain_H

#include "Segment.H"
#include <vector>

namespace chainCore
{

enum class RootCondition { free, pinned, clamped };

struct JointProperties
{
    double stiffness = 0;   // bending stiffness [N m/rad]
    double damping = 0;     // bending damping [N m s/rad]
};

class Chain
{
public:

    Chain
    (
        Dimension dim,
        const std::vector<SegmentProperties>& segments,
        RootCondition root = RootCondition::free
    );

    //- This chain made anew as the constructor makes one from the n
    //  segments s (every member as a new chain's), in the storage it holds:
    //  no allocation when it had as many segments and speeds (a cloud
    //  setting its chains from their parcels every carrier step)
    void remake(Dimension dim, const SegmentProperties* s, int n, RootCondition root = RootCondition::free);

    //- N equal segments
    static Chain uniform
    (
        Dimension dim, int nSegments, const SegmentProperties& seg,
        RootCondition root = RootCondition::free
    );

    // Configuration

        //- Straight chain starting at start along axis
        void setStraight(const Vec3& start, const Vec3& axis);

        //- Chain starting at start with segment axes along axes[i]
        //  (in 2D the axes must lie in the xy-plane)
        void setAxes(const Vec3& start, const std::vector<Vec3>& axes);

        //- Full configuration (first end and one quaternion per segment)
        void setConfiguration(const Vec3& start, const std::vector<Quat>& q);
        //- The same from n quaternions (n: the number of segments)
        void setConfiguration(const Vec3& start, const Quat* q, int n);

        //- Rigid motion: every point moves with v + omega x (x - xc)
        //  about the chain's mass centre xc
        void setRigidVelocity(const Vec3& v, const Vec3& omega);

        //- Generalized speeds
        void setSpeeds(const VecX& u);
        //- The same from n numbers (n: nDofs())
        void setSpeeds(const double* u, int n);
        const VecX& speeds() const { return u_; }
        VecX& speedsRef() { return u_; }

        //- Joint properties: joint j joins segments j and j+1
        void setJoint(int j, const JointProperties& jp);
        void setAllJoints(const JointProperties& jp);
        const JointProperties& joint(int j) const { return joints_[j]; }

        //- Rigid limit: the segments keep their relative orientations and
        //  the chain moves as one rigid body (one angular velocity). Resets
        //  the speeds to zero.
        void setRigid(bool rigid);
        bool rigid() const { return rigid_; }

        //- Root spring (clamped root): stiffness, damping, reference direction
        void setRootSpring(const JointProperties& jp, const Vec3& direction);

    // Access

        Dimension dim() const { return dim_; }
        int nSegments() const { return int(seg_.size()); }
        int nDofs() const { return nDofs_; }
        int nTranslationDofs() const { return nT_; }
        RootCondition root() const { return root_; }
        const SegmentProperties& segment(int i) const { return seg_[i]; }
        double mass() const { return mass_; }

        const Vec3& start() const { return r0_; }
        const Quat& orientation(int i) const { return q_[i]; }
        const Vec3& axis(int i) const { return t_[i]; }
        const Vec3& centre(int i) const { return c_[i]; }
        Vec3 segmentStart(int i) const { return c_[i] - 0.5*seg_[i].length*t_[i]; }
        Vec3 segmentEnd(int i) const { return c_[i] + 0.5*seg_[i].length*t_[i]; }
        Vec3 end() const { return segmentEnd(nSegments() - 1); }
        Vec3 velocity(int i) const;           // of the segment centre
        Vec3 omega(int i) const;              // of segment i
        Vec3 pointVelocity(int i, const Vec3& p) const;
        //- Every segment's centre velocity into v and angular velocity into
        //  w (nSegments each), in O(nSegments): the point velocity of p on
        //  segment i is then v[i] + w[i] x (p - centre(i))
        void segmentVelocities(Vec3* v, Vec3* w) const;
        Vec3 massCentre() const;
        //- The largest distance of a segment's end from the mass centre
        //  (xm: the mass centre, when the caller has it)
        double extent() const { return extent(massCentre()); }
        double extent(const Vec3& xm) const;

        //- Fastest point of the chain (bound): max over segments of
        //  |v_centre| + |omega| L/2
        double maxPointSpeed() const;

        //- Largest joint gap |end_i - start_{i+1}| relative to the length
        double jointError() const;

    // Loads (set by the caller before each step; fluid coupling plugs here)

        std::vector<Vec3>& externalForce() { return Fext_; }
        std::vector<Vec3>& externalTorque() { return Text_; }
        const std::vector<Vec3>& externalForce() const { return Fext_; }
        const std::vector<Vec3>& externalTorque() const { return Text_; }

        //- Contact forces of soft contact models (summed by the system)
        std::vector<Vec3>& contactForce() { return Fcon_; }
        std::vector<Vec3>& contactTorque() { return Tcon_; }

    // Dynamics

        //- Mass matrix and its factorization at the current configuration
        void updateMass();

        //- Generalized accelerations M^-1 Q at the current state
        void computeAcceleration(const Vec3& g);

        //- The same with the mass matrix kept (only the speeds changed)
        void recomputeAcceleration(const Vec3& g);
        const VecX& acceleration() const { return a_; }

        //- Jacobian of the world velocity of point p on segment i (3 x nDofs)
        void pointJacobian(int i, const Vec3& p, Mat3X& G) const;

        //- A plane contact's two rows of it, (n, t) = (n, z x n) times G
        //  (n in the plane, unit), into J (2 x nDofs, column major), with
        //  the same arithmetic as R^T G from pointJacobian but without G:
        //  the contact rows of a plane chain that is not rigid (false, J
        //  untouched, for any other: 3D, or one rotation for all segments;
        //  a free root's translation columns first, a pinned or clamped
        //  root's none)
        bool planeContactRows(int i, const Vec3& p, const Vec3& n, double* J) const;

        //- M^-1 at the current configuration (nDofs x nDofs), formed on
        //  first use after each mass update (only chains in contact need it)
        const MatX& inverseMass() const
        {
            if (!minvValid_) formInverseMass();
            return Minv_;
        }

        //- Advance the configuration with the current speeds over h
        //  (r0 += h v0; q_i = exp(h w_i) q_i)
        void drift(double h);

        double kineticEnergy() const;      // 1/2 u^T M u (mass must be current)
        double potentialEnergy(const Vec3& g) const;  // gravity + springs
        Vec3 linearMomentum() const;
        Vec3 angularMomentum(const Vec3& about) const;

        //- Total bending angle at joint j [rad] (0 = straight)
        double jointAngle(int j) const;

        //- Smallest angular frequency scale for the documented time step
        //  criterion: max over springs of sqrt(k/I) and c/I
        double springRate() const;

        //- Throws InputError on an unphysical chain
        void check() const;

    // Exchange (ghost copies of chains owned by another processor)

        //- The whole chain (structure, state, accelerations and loads) as
        //  numbers appended to out; unpack reads it back bit for bit
        void pack(std::vector<double>& out) const;
        static Chain unpack(const double*& p);

        //- Only the state, the accelerations and the loads, for a chain of
        //  the same structure; unpackState updates the kinematics and the
        //  mass matrix and keeps the packed accelerations
        void packState(std::vector<double>& out) const;
        void unpackState(const double*& p);

        //- Only the motion: positions, orientations, speeds and
        //  accelerations (motionSize() numbers), for a chain of the same
        //  structure whose loads are unchanged or sent apart (packLoads) and
        //  whose contact forces are none (impulse model) or found anew
        //  before they are used (spring-dashpot models: every sub-step);
        //  unpackMotion updates the kinematics and the mass matrix and keeps
        //  the packed accelerations
        void packMotion(std::vector<double>& out) const;
        void unpackMotion(const double*& p);
        int motionSize() const { return 3 + 4*nSegments() + 2*nDofs_; }

        //- Only the external loads
        void packLoads(std::vector<double>& out) const;
        void unpackLoads(const double*& p);


private:

    void updateKinematics();
    //- unpackMotion's numbers, without the updates
    void readMotion(const double*& p);
    Vec3 v0() const;
    void resize();
    //- First column of segment j's angular velocity in u
    int rotCol(int j) const { return nT_ + (rigid_ ? 0 : nR_*j); }
    //- Lever of omega_j in the velocity of point p on segment i
    Vec3 lever(int i, int j, const Vec3& p) const;
    //- Every centre lever is a fixed multiple of its segment's axis,
    //  a_ij = alpha_ij t_j (alpha depends on the segments' lengths and
    //  masses only), so the mass matrix's lever sums reduce to constants:
    //  C_jk = sum_i m_i alpha_ij alpha_ik and beta_j = sum_i m_i alpha_ij,
    //  set once per chain (row-major N x N; N for beta)
    void leverCoefficients();
    //- x <- M^-1 x with the current factor (nDofs numbers)
    void solveMass(double* x) const;
    //- Minv_ from the current factor (L^-T L^-1)
    void formInverseMass() const;
    //- Chains of up to this many segments keep their per-segment scratch
    //  (speeds, forces) on the stack (Chain.C: SegmentScratch)
    static constexpr int maxLevers_ = 8;
    Vec3 omegaOf(int j) const { return omegaFromSpeeds(u_, j); }
    Vec3 omegaFromSpeeds(const VecX& u, int j) const;
    void addSpringTorques(Vec3* T) const;

    Dimension dim_;
    RootCondition root_;
    std::vector<SegmentProperties> seg_;
    std::vector<JointProperties> joints_;
    JointProperties rootSpring_;
    Vec3 rootDirection_ = Vec3::UnitX();
    int nT_ = 0, nR_ = 0, nDofs_ = 0;
    bool rigid_ = false;
    double mass_ = 0;

    // state: base point (mass centre of a free chain, else the root)
    Vec3 xb_ = Vec3::Zero();
    Vec3 r0_ = Vec3::Zero();        // first end (derived)
    std::vector<Vec3> b_;           // mass-centre levers (free chains)
    std::vector<Quat> q_;
    VecX u_;

    // derived
    std::vector<Vec3> t_, c_;
    MatX L_;                    // Cholesky factor of M (lower triangle,
                                // diagonal inverted); M itself is not kept
    mutable MatX Minv_;
    mutable bool minvValid_ = false;
    VecX a_;


    // loads
    std::vector<Vec3> Fext_, Text_, Fcon_, Tcon_;

    // lever coefficients (leverCoefficients)
    std::vector<double> alpha_, C_, beta_;
};

} // namespace chainCore

#endif
