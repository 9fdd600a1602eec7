/*---------------------------------------------------------------------------*\
  chainFoam

Class
    Foam::chainCloudFunctions::laceyMixing

Description
    Lacey's mixing index of the coloured chains (typeId = colour) while the
    run goes, and the mixing rate fitted from it.

    Sampling grid: square (cubic in 3D) cells of size cellSize over the
    mesh bounds, starting at the bounds' minimum corner; each segment
    centre is one sample of its chain's colour (sample segments) or each
    mass centre (sample chains). Only cells holding at least minPerCell
    samples count (the bed, not the empty drum). For colour c with overall
    fraction p among the counted samples,
        s0^2 = p(1 - p)                         (segregated)
        sr^2 = p(1 - p)/n,  n = mean samples per counted cell  (random)
        s^2  = sum_i n_i (phi_i - p)^2 / sum_i n_i   (phi_i: fraction in cell i)
        M_c  = (s0^2 - s^2)/(s0^2 - sr^2)
    (Lacey 1954, J. Appl. Chem. 4, 257), and M = the mean of M_c over the
    colours present. M = 0 for segregated layers and about 1 when mixed.

    Mixing rate: a least-squares fit of ln(1 - M) = ln(1 - M0) - k (t - t0)
    over the samples from startTime on with M < maxFitM, i.e.
    M(t) = 1 - (1 - M0) exp(-k (t - t0)).
    \verbatim
    mixing
    {
        type        laceyMixing;
        cellSize    0.02;       // [m]
        minPerCell  10;
        sample      segments;   // segments | chains
        interval    0.05;       // [s] between samples (0: every step)
        startTime   0.5;        // [s] fit from here (colours set)
        maxFitM     0.9;
    }
    \endverbatim
    Writes lacey.dat (time, M, M per colour, counted cells, samples) and
    mixingRate.dat (k, M0, t0, number of points fitted).

\*---------------------------------------------------------------------------*/

#ifndef chainCloudFunctions_laceyMixing_H
#define chainCloudFunctions_laceyMixing_H

#include "chainCloudFunction.H"
#include "OFstream.H"
#include "boundBox.H"
#include "DynamicList.H"

namespace Foam
{
namespace chainCloudFunctions
{

class laceyMixing
:
    public chainCloudFunction
{
    scalar cellSize_;
    label minPerCell_;
    bool bySegments_;
    scalar interval_;
    scalar startTime_;
    scalar maxFitM_;
    label nColours_;
    scalar nextTime_;
    autoPtr<OFstream> file_;
    DynamicList<scalar> t_, M_;

    void writeRate() const;

public:

    TypeName("laceyMixing");

    laceyMixing(const dictionary& dict, chainCloud& owner, const word& name);

    //- Lacey index of the current state; per colour in Mc; returns M
    scalar index(scalarList& Mc, label& nCells, label& nSamples) const;

    virtual void postEvolve();
    virtual void write();
};

} // End namespace chainCloudFunctions
} // End namespace Foam

#endif
