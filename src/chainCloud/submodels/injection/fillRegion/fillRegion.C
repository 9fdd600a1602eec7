/*---------------------------------------------------------------------------*\
  chainFoam: fillRegion
\*---------------------------------------------------------------------------*/

#include "fillRegion.H"
#include "chainCloud.H"
#include "addToRunTimeSelectionTable.H"
#include "clockTime.H"

namespace Foam
{
namespace chainInjectionModels
{
    defineTypeNameAndDebug(fillRegion, 0);
    addToRunTimeSelectionTable(chainInjectionModel, fillRegion, dictionary);
}
}

using namespace chainCore;


Foam::chainInjectionModels::fillRegion::fillRegion
(
    const dictionary& dict,
    chainCloud& owner,
    const word& name
)
:
    chainInjectionModel(dict, owner, name),
    nChains_(0),
    box_(boundBox::greatBox),
    zoneName_(dict.getOrDefault<word>("cellZone", word::null)),
    zoneID_(-1),
    U0_(dict.getOrDefault<vector>("U0", Zero)),
    clearance_(dict.getCheckOrDefault<scalar>("clearance", 0.1*diameter_, scalarMinMax::ge(0))),
    maxAttempts_(dict.getCheckOrDefault<label>("maxAttempts", 200, labelMinMax::ge(1))),
    done_(false)
{
    const fvMesh& mesh = owner.mesh();
    if (!dict.found("box") && zoneName_.empty())
    {
        FatalIOErrorInFunction(dict)
            << "Injection model " << name << ": give the region as 'box' "
            << "((xmin ymin zmin) (xmax ymax zmax)) and/or 'cellZone' name"
            << exit(FatalIOError);
    }
    if (dict.found("box"))
    {
        const List<vector> b(dict.get<List<vector>>("box"));
        if (b.size() != 2 || cmptMin(b[1] - b[0]) < 0)
        {
            FatalIOErrorInFunction(dict)
                << "Entry 'box' of injection model " << name
                << " must be ((xmin ymin zmin) (xmax ymax zmax)), got " << b
                << exit(FatalIOError);
        }
        box_ = boundBox(b[0], b[1]);
    }
    if (!zoneName_.empty())
    {
        zoneID_ = mesh.cellZones().findZoneID(zoneName_);
        if (zoneID_ < 0)
        {
            FatalIOErrorInFunction(dict)
                << "Entry 'cellZone' of injection model " << name
                << ": no cellZone " << zoneName_ << "; valid zones: "
                << mesh.cellZones().names() << exit(FatalIOError);
        }
    }

    // region size from the cells whose centres lie in it
    scalar V = 0;
    forAll(mesh.cellCentres(), celli)
    {
        if
        (
            box_.contains(mesh.cellCentres()[celli])
         && (zoneID_ < 0 || mesh.cellZones().whichZone(celli) == zoneID_)
        )
        {
            V += mesh.cellVolumes()[celli];
        }
    }
    reduce(V, sumOp<scalar>());
    const scalar depth =
        owner.twoD() ? mesh.bounds().span().z() : 1.0;
    const scalar region = V/depth;
    const scalar perChain = owner.twoD()
        ? nSegments_*length_*diameter_
        : chainMass()/density_;

    const bool hasN = dict.found("nChains");
    const bool hasF = dict.found("volumeFraction");
    if (hasN == hasF)
    {
        FatalIOErrorInFunction(dict)
            << "Injection model " << name << ": give exactly one of "
            << "'nChains' and 'volumeFraction'" << exit(FatalIOError);
    }
    if (hasN)
    {
        nChains_ = getPositive<label>(dict, "nChains");
    }
    else
    {
        const scalar f = dict.getCheck<scalar>
        (
            "volumeFraction", scalarMinMax(0, 0.9)
        );
        nChains_ = label(f*region/perChain + 0.5);
    }
    Info<< "    region " << region << (owner.twoD() ? " m^2" : " m^3")
        << ", " << nChains_ << " chains: solid fraction "
        << nChains_*perChain/max(region, VSMALL) << endl;
}


bool Foam::chainInjectionModels::fillRegion::inRegion(const point& x) const
{
    if (!box_.contains(x)) return false;
    if (zoneID_ >= 0)
    {
        const fvMesh& mesh = owner_.mesh();
        const label celli = mesh.findCell(x);
        const bool in =
            celli >= 0 && mesh.cellZones().whichZone(celli) == zoneID_;
        return returnReduce(in, orOp<bool>());
    }
    return true;
}


void Foam::chainInjectionModels::fillRegion::inject(scalar t0, scalar t1)
{
    if (done_ || t1 < SOI_) return;
    done_ = true;

    reseed();
    clockTime clock;
    const fvMesh& mesh = owner_.mesh();
    boundBox bb(box_);
    bb = boundBox
    (
        max(bb.min(), mesh.bounds().min()),
        min(bb.max(), mesh.bounds().max())
    );
    segmentHash hash(length_ + diameter_ + clearance_, 0.5*diameter_);
    addExisting(hash);

    label placed = 0, attempts = 0;
    for (label k = 0; k < nChains_; ++k)
    {
        bool ok = false;
        for (label a = 0; a < maxAttempts_ && !ok; ++a)
        {
            ++attempts;
            const vector x
            (
                bb.min().x() + uniform01()*bb.span().x(),
                bb.min().y() + uniform01()*bb.span().y(),
                bb.min().z() + uniform01()*bb.span().z()
            );
            const std::vector<Vec3> axes = randomAxes();
            Chain c = makeChain(x, axes);
            if (hash.overlaps(c, clearance_)) continue;
            const Vec3 xc = c.massCentre();
            if (!inRegion(point(xc.x(), xc.y(), xc.z()))) continue;
            if (!fits(c, clearance_)) continue;
            const Vec3 U(U0_.x(), U0_.y(), U0_.z());
            c.setRigidVelocity(U, Vec3::Zero());
            if (!add(c)) continue;
            hash.add(c);
            ok = true;
        }
        if (!ok)
        {
            FatalIOErrorInFunction(dict_)
                << "Injection model " << name_ << " placed only " << placed
                << " of " << nChains_ << " chains after " << maxAttempts_
                << " attempts for the next one: lower nChains or "
                << "volumeFraction, enlarge the region, or raise maxAttempts"
                << exit(FatalIOError);
        }
        ++placed;
    }
    Info<< "Injection model " << name_ << ": placed " << placed
        << " chains in " << attempts << " attempts ("
        << clock.elapsedTime() << " s)" << endl;
}

// ************************************************************************* //
