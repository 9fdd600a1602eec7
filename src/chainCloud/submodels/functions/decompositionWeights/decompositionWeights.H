/*---------------------------------------------------------------------------*\
  chainFoam

Class
    Foam::chainCloudFunctions::decompositionWeights

Description
    Fibre-weighted decomposition: writes, at every write time, the cell
    field
        <field> = cellCost + segmentCost * n + contactCost * c + sweepCost * w
    with n the segment centres in the cell, c the contacts of those
    segments (a pair counts for both segments) and w the impulse solver's
    work on them in the step (each contact's sweeps, summed over the
    sub-steps: chainCore::ChainSystem::contactWork), averaged over every step
    since startTime (a moving bed: a drum's bed is where it is on average;
    before startTime, or with no step yet, the present chains), that
    decomposePar reads as cell weights with METIS, scotch or simple
    (decomposeParDict: weightField <field>;), so that a dense bed is shared
    evenly between the processors instead of the cells. The costs are
    relative: for a pure DEM run (chainDEMFoam) a cell costs almost nothing
    against a segment; for a coupled run a cell's gas solution counts.
    The work of a dense bed is in its contacts: with the impulse model
    (80 solver sweeps per sub-step) a contact costs about 40 segments in
    the rotary drum (a sub-step of its 1000 chains, ~4500 contacts, takes
    78 ms, against 0.4 us per segment for chains without contact), so
    contactCost (e.g. 40 x segmentCost = 800) weighs the contacts in.
    Measured on the drum on 2 ranks (tests/benchmarks/parallel.md; 0.4 s
    of turning, the same state): segments alone, 15 % apart in chain-core
    time per step, 28.6 and 30.5 s in two runs; contactCost 800, 8 % apart
    but the cut crossed more contacts (3557 against 3431 summed over the
    ranks, serial 2859) and took 30.5 s; contactCost 100, 32.9 s. Hence
    the default 0 (segments alone).
    The solver's work is where the time goes: an island of contacts sweeps
    until it converges, so a contact deep in the bed costs many times one
    in a loose cluster. On the drum from 2.6 to 2.7 s on 2 ranks, segments
    alone left the ranks 659,000 and 1,095,000 contact updates per step
    apart (chain-core time 0.074-0.098 and 0.126-0.129 s per step); with
    sweepCost 0.03 (w ~ 600 per segment and step in the bed: the work
    about as heavy as the segments) 925,000 and 997,000, 0.100 and
    0.115-0.118 s, and the run took 6.54 and 6.69 s against 6.93 and
    7.24 s (two runs each); sweepCost 0.1: 6.75 s; sweepCost 1: 6.93 and
    9.18 s (the cut follows the work alone and crosses the bed where the
    ghost chains cost most).
    \verbatim
    weights
    {
        type        decompositionWeights;
        field       chainWeight;    // default
        cellCost    1;              // default
        segmentCost 20;             // default
        contactCost 0;              // default
        sweepCost   0;              // default (the rotary drum: 0.03)
        startTime   0.6;            // average from (default: the start)
    }
    \endverbatim
    Usage (the rotary drum's Allrun): run a while in parallel with a plain
    decomposition, reconstructPar -latestTime, then decomposePar
    -latestTime -force with weightField chainWeight and go on (rebalancing
    at a restart).

\*---------------------------------------------------------------------------*/

#ifndef chainCloudFunctions_decompositionWeights_H
#define chainCloudFunctions_decompositionWeights_H

#include "chainCloudFunction.H"
#include "scalarField.H"

namespace Foam
{
namespace chainCloudFunctions
{

class decompositionWeights
:
    public chainCloudFunction
{
    word field_;
    scalar cellCost_, segmentCost_, contactCost_, sweepCost_, startTime_;
    scalarField sum_;
    label nSamples_;

    //- The chains' cost per cell now: segmentCost per segment centre,
    //  contactCost per contact of the segment
    scalarField cost() const;

public:

    TypeName("decompositionWeights");

    decompositionWeights(const dictionary& dict, chainCloud& owner, const word& name);

    virtual void postEvolve();
    virtual void write();
};

} // End namespace chainCloudFunctions
} // End namespace Foam

#endif
