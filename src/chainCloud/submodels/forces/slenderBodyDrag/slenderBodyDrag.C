/*---------------------------------------------------------------------------*\
  chainFoam: slenderBodyDrag
\*---------------------------------------------------------------------------*/

#include "slenderBodyDrag.H"
#include "chainCloud.H"
#include "addToRunTimeSelectionTable.H"
#include "mathematicalConstants.H"

namespace Foam
{
namespace chainForceModels
{
    defineTypeNameAndDebug(slenderBodyDrag, 0);
    addToRunTimeSelectionTable(chainForceModel, slenderBodyDrag, dictionary);
}
}

const Foam::Enum<Foam::chainForceModels::slenderBodyDrag::voidageCorrection>
Foam::chainForceModels::slenderBodyDrag::voidageCorrectionNames
({
    { voidageCorrection::none, "none" },
    { voidageCorrection::WenYu, "WenYu" },
    { voidageCorrection::DiFelice, "DiFelice" },
    { voidageCorrection::GidaspowErgun, "GidaspowErgun" },
});

using namespace chainCore;


Foam::chainForceModels::slenderBodyDrag::slenderBodyDrag
(
    const dictionary& dict,
    chainCloud& owner,
    const word& name
)
:
    chainForceModel(dict, owner, name),
    coupled_(owner.coupled()),
    rho_(coupled_ ? 0 : dict.getCheck<scalar>("rhoGas", scalarMinMax::ge(SMALL))),
    mu_(coupled_ ? 0 : dict.getCheck<scalar>("muGas", scalarMinMax::ge(SMALL))),
    U_(coupled_ ? Zero : dict.getOrDefault<vector>("Ugas", Zero)),
    correction_
    (
        voidageCorrectionNames.getOrDefault
        (
            "voidageCorrection", dict, voidageCorrection::none
        )
    ),
    inertialTorque_(dict.getOrDefault<bool>("inertialTorque", true)),
    tauMin_(GREAT)
{
    if (!coupled_ && owner.twoD() && mag(U_.z()) > SMALL)
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'Ugas' of " << name << " must lie in the xy-plane "
            << "(2D case), got " << U_ << exit(FatalIOError);
    }
}


Foam::scalar Foam::chainForceModels::slenderBodyDrag::Cn(scalar Re)
{
    Re = max(Re, 1e-12);
    if (Re < 0.1)
    {
        return 8*constant::mathematical::pi/(Re*(2.002 - std::log(Re)));
    }
    return 11*std::pow(Re, -0.75) + 0.9*(1 - std::exp(-1000/Re))
        + 1.2*(1 - std::exp(-std::pow(Re/4500, 0.7)));
}


Foam::scalar Foam::chainForceModels::slenderBodyDrag::Ct(scalar Re, scalar p)
{
    Re = max(Re, 1e-12);
    const scalar slender = 4/(Re*max(std::log(2*p) - 0.807, 0.5));
    return max(slender, 1.328/std::sqrt(Re*p));
}


chainCore::Vec3 Foam::chainForceModels::slenderBodyDrag::forcePerLength
(
    const Vec3& w,
    const Vec3& t,
    scalar d,
    scalar L,
    scalar rho,
    scalar mu,
    scalar eps,
    voidageCorrection corr
)
{
    const scalar pi = constant::mathematical::pi;
    eps = min(max(eps, SMALL), 1.0);
    if (corr == voidageCorrection::GidaspowErgun && eps < 0.8)
    {
        // Ergun's bed resistance on the segment's share of the volume
        const scalar dv = std::cbrt(1.5*d*d*L);
        const scalar sphericity = pi*dv*dv/(pi*d*L + 0.5*pi*d*d);
        const scalar de = sphericity*dv;
        const scalar beta =
            150*sqr(1 - eps)*mu/(eps*de*de) + 1.75*(1 - eps)*rho*w.norm()/de;
        return (beta*0.25*pi*d*d/((1 - eps)*eps))*w;
    }
    const Vec3 wt = w.dot(t)*t;
    const Vec3 wn = w - wt;
    const scalar Ren = rho*d*wn.norm()/mu;
    const scalar Ret = rho*d*wt.norm()/mu;
    Vec3 f =
        (0.5*rho*Cn(Ren)*d*wn.norm())*wn
      + (0.5*rho*Ct(Ret, L/d)*pi*d*wt.norm())*wt;
    switch (corr)
    {
        case voidageCorrection::none:
            break;
        case voidageCorrection::WenYu:
        case voidageCorrection::GidaspowErgun:
            f *= std::pow(eps, -2.65);
            break;
        case voidageCorrection::DiFelice:
        {
            const scalar Re = max(eps*rho*d*w.norm()/mu, 1e-12);
            const scalar chi =
                3.7 - 0.65*std::exp(-0.5*sqr(1.5 - std::log10(Re)));
            f *= std::pow(eps, -chi);
            break;
        }
    }
    return f;
}


void Foam::chainForceModels::slenderBodyDrag::prepare
(
    const std::vector<Chain>& chains
)
{
    tauMin_ = GREAT;
    // the cloud's own chains (ghosts take their owners' loads)
    const size_t nOwn = std::min(chains.size(), size_t(owner_.nOwned()));
    samples_.resize(nOwn);
    const scalar g = 0.5/std::sqrt(3.0);         // Gauss points at +-L/(2 sqrt 3)
    const chainCloud::carrierFields* gas = coupled_ ? &owner_.carrier() : nullptr;
    for (size_t ci = 0; ci < nOwn; ++ci)
    {
        const Chain& c = chains[ci];
        std::vector<sample>& s = samples_[ci];
        s.resize(2*c.nSegments());
        label last = -1;    // the cell of the sample before (the next's hint)
        for (int i = 0; i < c.nSegments(); ++i)
        {
            const scalar L = c.segment(i).length;
            for (int k = 0; k < 2; ++k)
            {
                sample& sk = s[2*i + k];
                if (!gas)
                {
                    sk.cell = -1;
                    sk.U = Vec3(U_.x(), U_.y(), U_.z());
                    sk.rho = rho_;
                    sk.mu = mu_;
                    sk.eps = 1;
                    continue;
                }
                const Vec3 x = c.centre(i) + (k ? g : -g)*L*c.axis(i);
                sk.cell = owner_.findCell(x, label(ci), last);
                last = sk.cell;
                const vector u = gas->U[sk.cell];
                sk.U = Vec3(u.x(), u.y(), owner_.twoD() ? 0 : u.z());
                sk.rho = gas->rho[sk.cell];
                sk.mu = gas->mu[sk.cell];
                sk.eps = gas->alpha[sk.cell];
            }
        }
    }
}


void Foam::chainForceModels::slenderBodyDrag::addForces
(
    const label chaini,
    const Chain& c,
    std::vector<Vec3>& F,
    std::vector<Vec3>& T
)
{
    const scalar g = 0.5/std::sqrt(3.0);
    std::vector<sample>& s = samples_[chaini];
    for (int i = 0; i < c.nSegments(); ++i)
    {
        const SegmentProperties& sp = c.segment(i);
        const Vec3& t = c.axis(i);
        const Vec3& xc = c.centre(i);
        const scalar ds = 0.5*sp.length;          // Gauss weight
        Vec3 Fi = Vec3::Zero(), Ti = Vec3::Zero();
        scalar wMax = 0;
        Vec3 wMean = Vec3::Zero();      // the slip at the centre (linear in s)
        for (int k = 0; k < 2; ++k)
        {
            sample& sk = s[2*i + k];
            const Vec3 r = (k ? g : -g)*sp.length*t;
            const Vec3 w = sk.U - c.pointVelocity(i, xc + r);
            const Vec3 f = ds*forcePerLength
            (
                w, t, sp.diameter, sp.length, sk.rho, sk.mu, sk.eps,
                correction_
            );
            Fi += f;
            Ti += r.cross(f);
            wMax = max(wMax, w.norm());
            wMean += 0.5*w;
            if (coupled_)
            {
                // the reaction on the gas (transfer), and its
                // linearisation |f|/|w| for the implicit part
                sk.f = f;
                sk.K = w.norm() > VSMALL ? f.norm()/w.norm() : 0;
            }
        }
        if (inertialTorque_)
        {
            // fluid inertia turns a segment broadside to its slip:
            // T = -5 pi/24 rho |w|^2 L^3 (t.w^)(t x w^)/(ln p)^2 (Khayat &
            // Cox 1989, J. Fluid Mech. 209 435), slip at the segment centre
            const scalar wn = wMean.norm();
            if (wn > VSMALL)
            {
                const Vec3 wh = wMean/wn;
                const scalar lnp = std::log(max(sp.length/sp.diameter, 2.0));
                const scalar rho = 0.5*(s[2*i].rho + s[2*i + 1].rho);
                Ti -= (5*constant::mathematical::pi/24*rho*wn*wn
                    *std::pow(sp.length, 3)/sqr(lnp)*t.dot(wh))*t.cross(wh);
            }
        }
        F[i] += Fi;
        T[i] += Ti;
        // velocity relaxation time of the segment: m |w| / |F|
        if (Fi.norm() > VSMALL && wMax > 1e-9)
        {
            tauMin_ = min(tauMin_, sp.mass()*wMax/Fi.norm());
        }
    }
}

void Foam::chainForceModels::slenderBodyDrag::transfer
(
    const label chaini,
    const scalar h
)
{
    // the reaction on the gas over the sub-step, in the order addForces
    // found the forces
    if (!coupled_ || !(h > 0)) return;
    for (const sample& sk : samples_[chaini])
    {
        const Vec3& f = sk.f;
        owner_.addMomentumTransfer(sk.cell, -h*vector(f.x(), f.y(), f.z()), h*sk.K);
    }
}


// ************************************************************************* //
