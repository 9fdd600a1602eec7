/*---------------------------------------------------------------------------*\
  chainCore: contact models
\*---------------------------------------------------------------------------*/

#include "ContactModel.H"
#include <cmath>
#include <limits>
#include <sstream>

namespace chainCore
{

void ContactParameters::check() const
{
    auto fail = [](const std::string& entry, const std::string& rule, double v)
    {
        std::ostringstream os;
        os << "entry '" << entry << "' = " << v << " is out of range: " << rule;
        throw InputError(os.str());
    };
    if (!(restitution >= 0 && restitution <= 1)) fail("restitution", "0 <= e <= 1", restitution);
    if (!(friction >= 0)) fail("friction", "mu >= 0", friction);
    if (!(restitutionThreshold >= 0)) fail("restitutionThreshold", ">= 0", restitutionThreshold);
    if (!(recoverySpeed >= 0)) fail("recoverySpeed", ">= 0", recoverySpeed);
    if (!(stiffness > 0)) fail("stiffness", "> 0", stiffness);
    if (!(tangentialStiffnessRatio >= 0)) fail("tangentialStiffnessRatio", ">= 0", tangentialStiffnessRatio);
    if (!(youngsModulus > 0)) fail("youngsModulus", "> 0", youngsModulus);
    if (!(poissonsRatio > -1 && poissonsRatio < 0.5)) fail("poissonsRatio", "-1 < nu < 0.5", poissonsRatio);
    if (!(maxImpactVelocity > 0)) fail("maxImpactVelocity", "> 0", maxImpactVelocity);
}


std::vector<std::string> ContactModel::types()
{
    return {"impulse", "linearSpringDashpot", "hertzMindlin"};
}


std::unique_ptr<ContactModel> ContactModel::New
(
    const std::string& type, const ContactParameters& p
)
{
    if (type == "impulse") return std::make_unique<ImpulseContact>(p);
    if (type == "linearSpringDashpot") return std::make_unique<LinearSpringDashpotContact>(p);
    if (type == "hertzMindlin") return std::make_unique<HertzMindlinContact>(p);
    std::ostringstream os;
    os << "Unknown contact model type " << type << "; valid types are:";
    for (const auto& t : types()) os << ' ' << t;
    throw InputError(os.str());
}


void ContactModel::force
(
    const SoftContactState&, Vec3&, double& Fn, Vec3& Ft
) const
{
    Fn = 0;
    Ft.setZero();
}


double ContactModel::criticalTimeStep(double, double) const
{
    return std::numeric_limits<double>::infinity();
}


void ContactModel::tangential
(
    const SoftContactState& s, double kt, double ct, double mu,
    double Fn, Vec3& history, Vec3& Ft
)
{
    history += s.vt*s.dt;
    Ft = -kt*history - ct*s.vt;
    const double cap = mu*std::abs(Fn);
    const double f = Ft.norm();
    if (f > cap)
    {
        // sliding: force at the Coulomb limit, spring consistent with it
        Ft *= (f > 0) ? cap/f : 0.0;
        history = (kt > 0) ? Vec3(-(Ft + ct*s.vt)/kt) : Vec3::Zero();
    }
}


// * * * * * * * * * * * * * linear spring-dashpot * * * * * * * * * * * * * //

double LinearSpringDashpotContact::dampingRatio() const
{
    const double e = p_.restitution;
    if (e <= 0) return 1;
    const double l = std::log(e);
    return -l/std::sqrt(pi*pi + l*l);
}


void LinearSpringDashpotContact::force
(
    const SoftContactState& s, Vec3& history, double& Fn, Vec3& Ft
) const
{
    const double kn = p_.stiffness;
    const double cn = 2*dampingRatio()*std::sqrt(s.mEff*kn);
    Fn = std::max(0.0, kn*s.overlap - cn*s.vn);
    const double kt = p_.tangentialStiffnessRatio*kn;
    const double ct = 2*dampingRatio()*std::sqrt(s.mEff*kt);
    tangential(s, kt, ct, p_.friction, Fn, history, Ft);
}


double LinearSpringDashpotContact::criticalTimeStep(double mEff, double) const
{
    const double kn = p_.stiffness;
    const double z = dampingRatio();
    const double w0 = std::sqrt(kn/mEff);
    const double wd = w0*std::sqrt(std::max(1 - z*z, 1e-12));
    return pi/wd;     // contact duration t_c
}


// * * * * * * * * * * * * * * * Hertz-Mindlin  * * * * * * * * * * * * * * //

void HertzMindlinContact::force
(
    const SoftContactState& s, Vec3& history, double& Fn, Vec3& Ft
) const
{
    const double E = p_.youngsModulus, nu = p_.poissonsRatio;
    const double Estar = E/(2*(1 - nu*nu));             // identical bodies
    const double G = E/(2*(1 + nu));
    const double Gstar = G/(2*(2 - nu));
    const double e = std::max(p_.restitution, 1e-12);
    const double le = std::log(e);
    const double beta = le/std::sqrt(le*le + pi*pi);
    const double a = std::sqrt(s.rEff*s.overlap);
    const double Sn = 2*Estar*a;
    const double St = 8*Gstar*a;
    const double cn = -2*std::sqrt(5.0/6.0)*beta*std::sqrt(Sn*s.mEff);
    const double ct = -2*std::sqrt(5.0/6.0)*beta*std::sqrt(St*s.mEff);
    Fn = std::max(0.0, 4.0/3.0*Estar*a*s.overlap - cn*s.vn);
    tangential(s, St, ct, p_.friction, Fn, history, Ft);
}


double HertzMindlinContact::criticalTimeStep(double mEff, double rEff) const
{
    const double E = p_.youngsModulus, nu = p_.poissonsRatio;
    const double Estar = E/(2*(1 - nu*nu));
    // Hertz contact time at the largest expected impact velocity
    return 2.87*std::pow
    (
        mEff*mEff/(rEff*Estar*Estar*p_.maxImpactVelocity), 0.2
    );
}

} // namespace chainCore
