/*---------------------------------------------------------------------------*\
  chainCore

Description
    Material and shape of one rigid slender segment: a solid circular
    cylinder of length L and diameter d (its contact shape is the capsule of
    radius d/2 around its axis).

    Mass m = rho pi d^2 L / 4; about the centre, I_axial = m d^2/8 and
    I_transverse = m (L^2/12 + d^2/16) (solid cylinder).

\*---------------------------------------------------------------------------*/
#ifndef chainCore_Segment_H
#define chainCore_Segment_H

#include "Types.H"

namespace chainCore
{

struct SegmentProperties
{
    double length   = 5e-3;     // [m]
    double diameter = 3.4e-4;   // [m]
    double density  = 1000;     // [kg/m^3]

    double volume() const { return pi*diameter*diameter*length/4; }
    double mass() const { return density*volume(); }
    double radius() const { return diameter/2; }
    double inertiaAxial() const { return mass()*diameter*diameter/8; }
    double inertiaTransverse() const
    {
        return mass()*(length*length/12 + diameter*diameter/16);
    }

    //- Throws InputError naming the offending property
    void check() const
    {
        if (!(length > 0)) throw InputError("segment length must be > 0");
        if (!(diameter > 0)) throw InputError("segment diameter must be > 0");
        if (!(density > 0)) throw InputError("segment density must be > 0");
    }
};

} // namespace chainCore

#endif
