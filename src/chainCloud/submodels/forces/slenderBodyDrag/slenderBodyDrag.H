/*---------------------------------------------------------------------------*\
  chainFoam

Class
    Foam::chainForceModels::slenderBodyDrag

Description
    Drag of the gas on each segment, treated as a slender circular cylinder
    whose normal and axial resistances differ (the cross-flow or
    independence principle, Hoerner 1965): at points s along the axis the
    slip w = u_gas - (v_c + omega x s t) splits into w_t = (w.t) t and
    w_n = w - w_t, and per unit length
        f_n = 1/2 rho C_n(Re_n) d |w_n| w_n,     Re_n = rho d |w_n|/mu
        f_t = 1/2 rho C_t(Re_t) pi d |w_t| w_t,  Re_t = rho d |w_t|/mu
    integrated by 2-point Gauss quadrature along the segment, which also
    gives the torque about its centre (and damps tumbling). The gas
    velocity, density, viscosity and void fraction are sampled at the
    Gauss points once per carrier step (the cell value of the cell holding
    the point); the slip follows the segment over the chain core's
    sub-steps.

    C_n, infinite circular cylinder in cross-flow:
        Re < 0.1:  8 pi/(Re (2.002 - ln Re))                (Lamb 1911 /
                   Oseen; 2.002 = 1/2 - gamma + ln 8)
        else:      11 Re^-0.75 + 0.9 (1 - exp(-1000/Re))
                   + 1.2 (1 - exp(-(Re/4500)^0.7))          (smooth fit to
                   Hoerner's data, 0.1 <= Re <= 2e5; PHYSICS.md 1.2)
    C_t, axial skin friction, the larger of
        4/(Re (ln 2p - 0.807))   (slender body, Cox 1970 J. Fluid Mech. 44
                                  791; p = L/d)
        1.328/sqrt(Re p)         (laminar boundary layer along the
                                  segment: Blasius' mean skin friction of
                                  a plate of length L, Re_L = Re p; the
                                  4/sqrt(Re) of Thom gathered in PHYSICS.md
                                  1.3 is unverified and would make the
                                  axial drag exceed the normal one)

    Fluid inertia turns a segment broadside to its slip w (the cross-flow
    forces alone exert no torque in a uniform slip, so a fibre aligned with
    an updraft would never turn): with cos theta = t.w/|w|,
        T = -5 pi/24 rho |w|^2 L^3 cos theta (t x w/|w|)/(ln p)^2
    (Khayat & Cox 1989, J. Fluid Mech. 209 435; slender body, small
    Re_L; used here at all Re as the leading orientation effect).
    inertialTorque false switches it off.

    Dense suspensions (voidageCorrection, gas fraction eps at the point):
        none            the isolated cylinder (default)
        WenYu           force x eps^-2.65        (Wen & Yu 1966)
        DiFelice        force x eps^-chi, chi = 3.7 - 0.65 exp(-(1.5 -
                        log10 Re)^2/2), Re = eps rho d |w|/mu (Di Felice
                        1994, Int. J. Multiphase Flow 20 153)
        GidaspowErgun   eps >= 0.8: WenYu; eps < 0.8: Ergun (1952) for the
                        bed, f = beta V w/((1 - eps) eps) with
                        beta = 150 (1-eps)^2 mu/(eps d_e^2)
                             + 1.75 (1-eps) rho |w|/d_e,
                        d_e = sphericity x volume-equivalent diameter of
                        the segment (Gidaspow 1994). The 1/eps makes the
                        gas's pressure gradient Ergun's in the solver's
                        momentum form (the gas carries the whole pressure
                        gradient, as in DPMFoam).

    Settings (constant/<cloud>Properties, forceModels):
    \verbatim
    drag
    {
        type              slenderBodyDrag;
        voidageCorrection none;     // none | WenYu | DiFelice | GidaspowErgun
        inertialTorque    true;     // turn broadside (Khayat & Cox)
        // pure DEM (no gas solved): a uniform gas
        rhoGas  1.2;  muGas 1.8e-5;  Ugas (0 0 0);
    }
    \endverbatim
    With the coupled solver the gas fields are used and the reaction of the
    drag goes to the gas (semi-implicitly: chainCloud::SU); rhoGas, muGas
    and Ugas are then not read.

\*---------------------------------------------------------------------------*/

#ifndef chainForceModels_slenderBodyDrag_H
#define chainForceModels_slenderBodyDrag_H

#include "chainForceModel.H"
#include "vector.H"
#include "Enum.H"

namespace Foam
{
namespace chainForceModels
{

class slenderBodyDrag
:
    public chainForceModel
{
public:

    enum class voidageCorrection { none, WenYu, DiFelice, GidaspowErgun };
    static const Enum<voidageCorrection> voidageCorrectionNames;

private:

    //- Gas seen at one Gauss point, and (coupled) the force the last
    //  addForces found there with its linearisation |f|/|w| (transfer)
    struct sample
    {
        label cell;
        chainCore::Vec3 U;
        scalar rho, mu, eps;
        chainCore::Vec3 f;
        scalar K;
    };

    bool coupled_;
    scalar rho_, mu_;
    vector U_;
    voidageCorrection correction_;
    bool inertialTorque_;
    scalar tauMin_;

    //- Per chain (core order), 2 samples per segment
    std::vector<std::vector<sample>> samples_;

public:

    TypeName("slenderBodyDrag");

    slenderBodyDrag(const dictionary& dict, chainCloud& owner, const word& name);

    //- Normal and axial coefficients of the isolated cylinder
    static scalar Cn(scalar Re);
    static scalar Ct(scalar Re, scalar aspect);

    //- Force per unit length on a cylinder of diameter d and aspect ratio
    //  p in a slip w (relative to its axis t), gas rho and mu, with the
    //  voidage correction at gas fraction eps (length of the segment L)
    static chainCore::Vec3 forcePerLength
    (
        const chainCore::Vec3& w,
        const chainCore::Vec3& t,
        scalar d,
        scalar L,
        scalar rho,
        scalar mu,
        scalar eps,
        voidageCorrection corr
    );

    virtual void prepare(const std::vector<chainCore::Chain>& chains);

    virtual void addForces
    (
        const label chaini,
        const chainCore::Chain& c,
        std::vector<chainCore::Vec3>& F,
        std::vector<chainCore::Vec3>& T
    );

    virtual void transfer(const label chaini, const scalar h);

    virtual scalar relaxationTime() const { return tauMin_; }
};

} // End namespace chainForceModels
} // End namespace Foam

#endif
