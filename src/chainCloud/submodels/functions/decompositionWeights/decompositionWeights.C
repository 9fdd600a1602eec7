/*---------------------------------------------------------------------------*\
  chainFoam: decompositionWeights
\*---------------------------------------------------------------------------*/

#include "decompositionWeights.H"
#include "chainCloud.H"
#include "volFields.H"
#include "zeroGradientFvPatchFields.H"
#include "addToRunTimeSelectionTable.H"

namespace Foam
{
namespace chainCloudFunctions
{
    defineTypeNameAndDebug(decompositionWeights, 0);
    addToRunTimeSelectionTable(chainCloudFunction, decompositionWeights, dictionary);
}
}


Foam::chainCloudFunctions::decompositionWeights::decompositionWeights
(
    const dictionary& dict,
    chainCloud& owner,
    const word& name
)
:
    chainCloudFunction(dict, owner, name),
    field_(dict.getOrDefault<word>("field", "chainWeight")),
    cellCost_(dict.getOrDefault<scalar>("cellCost", 1)),
    segmentCost_(dict.getOrDefault<scalar>("segmentCost", 20)),
    contactCost_(dict.getOrDefault<scalar>("contactCost", 0)),
    sweepCost_(dict.getOrDefault<scalar>("sweepCost", 0)),
    startTime_(dict.getOrDefault<scalar>("startTime", -GREAT)),
    sum_(owner.mesh().nCells(), 0),
    nSamples_(0)
{
    if (!(cellCost_ > 0))
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'cellCost' of " << name << " must be > 0 (decomposePar "
            << "divides the weights by their minimum): " << cellCost_
            << exit(FatalIOError);
    }
    if (segmentCost_ < 0)
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'segmentCost' of " << name << " must be >= 0: "
            << segmentCost_ << exit(FatalIOError);
    }
    if (sweepCost_ < 0)
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'sweepCost' of " << name << " must be >= 0: "
            << sweepCost_ << exit(FatalIOError);
    }
    if (contactCost_ < 0)
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'contactCost' of " << name << " must be >= 0: "
            << contactCost_ << exit(FatalIOError);
    }
}


Foam::scalarField
Foam::chainCloudFunctions::decompositionWeights::cost() const
{
    const fvMesh& mesh = owner_.mesh();
    scalarField n(mesh.nCells(), 0);
    const Map<labelList> contacts
    (
        contactCost_ > 0 ? owner_.segmentContacts() : Map<labelList>()
    );
    const Map<scalarList> work
    (
        sweepCost_ > 0 ? owner_.segmentWork() : Map<scalarList>()
    );
    for (const chainParcel& p : owner_)
    {
        // (the chain as the cloud advanced it, not built anew each step)
        std::unique_ptr<chainCore::Chain> made;
        const chainCore::Chain& c = owner_.chainOf(p, made);
        const auto cc = contacts.cfind(p.chainId());
        const auto cw = work.cfind(p.chainId());
        for (int i = 0; i < c.nSegments(); ++i)
        {
            // searched from the chain's own cell outwards (a search of the
            // whole mesh per segment and step was 5 % of a drum step)
            label celli = owner_.findCellNear(c.centre(i), p.cell());
            if (celli < 0) celli = p.cell();
            n[celli] += segmentCost_;
            if (cc.found() && i < cc().size()) n[celli] += contactCost_*cc()[i];
            if (cw.found() && i < cw().size()) n[celli] += sweepCost_*cw()[i];
        }
    }
    return n;
}


void Foam::chainCloudFunctions::decompositionWeights::postEvolve()
{
    const Time& rt = owner_.mesh().time();
    if (rt.value() < startTime_ - 0.5*rt.deltaTValue()) return;
    sum_ += cost();
    ++nSamples_;
}


void Foam::chainCloudFunctions::decompositionWeights::write()
{
    const fvMesh& mesh = owner_.mesh();
    volScalarField w
    (
        IOobject
        (
            field_,
            mesh.time().timeName(),
            mesh,
            IOobject::NO_READ,
            IOobject::NO_WRITE,
            false
        ),
        mesh,
        dimensionedScalar("cellCost", dimless, cellCost_),
        zeroGradientFvPatchScalarField::typeName
    );
    w.primitiveFieldRef() += nSamples_ ? scalarField(sum_/scalar(nSamples_)) : cost();
    w.correctBoundaryConditions();
    w.write();
}

// ************************************************************************* //
