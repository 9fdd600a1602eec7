/*---------------------------------------------------------------------------*\
  chainCore

Class
    chainCore::ContactModel

Description
    How two segments (or a segment and a wall) interact when they touch.
    Selected at run time by name (ContactModel::New):

    impulse
        The papers' model: the impulse theorem at each contact with Poisson
        (kinetic) restitution, P_restitution = e P_compression, and Coulomb
        friction with stick and slide (|P_t| <= mu P_n) during both phases.
        Simultaneous contacts are solved together by projected Gauss-Seidel
        on the contact impulses (sequential impulses, Moreau-Jean): the
        joints' reactions are part of each chain's mass matrix, so a
        contact feels the whole fibre it belongs to. Impacts slower than
        restitutionThreshold are perfectly inelastic, so a resting bed
        neither bounces nor jitters (default 0.01 m/s: a rebound below it
        would rise 5 um), and so are enduring contacts, those that carried
        load at the end of the previous step (load passed on through a
        pile, or what the iterative solve left there, is no collision);
        overlaps deeper than 1e-3 d are removed by a split
        impulse at no more than recoverySpeed.

    linearSpringDashpot
        Cundall & Strack (1979): F_n = k_n delta + c_n v_n with
        c_n = 2 zeta sqrt(m* k_n), zeta = -ln e / sqrt(pi^2 + ln^2 e), so the
        same e means the same normal restitution as in the impulse model;
        tangential spring k_t = tangentialStiffnessRatio k_n with history
        (the spring elongation), capped by mu |F_n| (slip resets it).
        Contact time t_c = pi / sqrt(k_n/m* - (c_n/2m*)^2).

    hertzMindlin
        Hertz normal force (4/3) E* sqrt(R*) delta^3/2 and Mindlin tangential
        stiffness 8 G* sqrt(R* delta) with history, damping as LIGGGHTS'
        hertz/history (Tsuji): c = 2 sqrt(5/6) beta sqrt(S m*),
        beta = ln e / sqrt(ln^2 e + pi^2). R* from the capsule radii
        (r_A r_B/(r_A + r_B); r_A against a wall).

    Inputs common to all: restitution e in [0,1], friction mu >= 0.

\*---------------------------------------------------------------------------*/
#ifndef chainCore_ContactModel_H
#define chainCore_ContactModel_H

#include "Types.H"
#include <memory>
#include <string>
#include <vector>

namespace chainCore
{

struct ContactParameters
{
    // all models
    double restitution = 0.5;
    double friction = 0.5;

    // impulse
    double restitutionThreshold = 1e-2;   // [m/s]
    double recoverySpeed = 0.01;          // [m/s]

    // linearSpringDashpot
    double stiffness = 100;               // k_n [N/m]
    double tangentialStiffnessRatio = 2.0/7.0;

    // hertzMindlin
    double youngsModulus = 5e7;           // [Pa]
    double poissonsRatio = 0.3;
    double maxImpactVelocity = 5;         // [m/s] for its time step

    //- Throws InputError naming the entry that is out of range
    void check() const;
};


//- Inputs of a soft contact at one instant
struct SoftContactState
{
    double overlap;     // delta > 0
    double vn;          // normal relative velocity (A minus B along n, > 0 separating)
    Vec3 vt;            // tangential relative velocity
    double mEff;        // effective mass
    double rEff;        // effective radius
    double dt;          // step (history increment)
};


class ContactModel
{
public:

    explicit ContactModel(const ContactParameters& p) : p_(p) { p_.check(); }
    virtual ~ContactModel() = default;

    virtual std::string type() const = 0;
    virtual bool impulsive() const = 0;

    //- Soft models: normal and tangential force on A (along n and in the
    //  tangent plane); history is the tangential spring, updated in place
    virtual void force
    (
        const SoftContactState& s, Vec3& history, double& Fn, Vec3& Ft
    ) const;

    //- Largest stable step for a contact of this effective mass and radius
    virtual double criticalTimeStep(double mEff, double rEff) const;

    const ContactParameters& parameters() const { return p_; }

    //- Run-time selection
    static std::unique_ptr<ContactModel> New
    (
        const std::string& type, const ContactParameters& p
    );
    static std::vector<std::string> types();

protected:

    //- Tangential spring-dashpot with Coulomb cap (shared by soft models)
    static void tangential
    (
        const SoftContactState& s, double kt, double ct, double mu,
        double Fn, Vec3& history, Vec3& Ft
    );

    ContactParameters p_;
};


class ImpulseContact : public ContactModel
{
public:
    using ContactModel::ContactModel;
    std::string type() const override { return "impulse"; }
    bool impulsive() const override { return true; }
};


class LinearSpringDashpotContact : public ContactModel
{
public:
    using ContactModel::ContactModel;
    std::string type() const override { return "linearSpringDashpot"; }
    bool impulsive() const override { return false; }
    void force(const SoftContactState&, Vec3&, double&, Vec3&) const override;
    double criticalTimeStep(double mEff, double rEff) const override;
    double dampingRatio() const;
};


class HertzMindlinContact : public ContactModel
{
public:
    using ContactModel::ContactModel;
    std::string type() const override { return "hertzMindlin"; }
    bool impulsive() const override { return false; }
    void force(const SoftContactState&, Vec3&, double&, Vec3&) const override;
    double criticalTimeStep(double mEff, double rEff) const override;
};

} // namespace chainCore

#endif
