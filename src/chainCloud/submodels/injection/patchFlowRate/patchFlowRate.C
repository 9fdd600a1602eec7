/*---------------------------------------------------------------------------*\
  chainFoam: patchFlowRate
\*---------------------------------------------------------------------------*/

#include "patchFlowRate.H"
#include "chainCloud.H"
#include "addToRunTimeSelectionTable.H"

namespace Foam
{
namespace chainInjectionModels
{
    defineTypeNameAndDebug(patchFlowRate, 0);
    addToRunTimeSelectionTable(chainInjectionModel, patchFlowRate, dictionary);
}
}

using namespace chainCore;


Foam::chainInjectionModels::patchFlowRate::patchFlowRate
(
    const dictionary& dict,
    chainCloud& owner,
    const word& name
)
:
    chainInjectionModel(dict, owner, name),
    patchName_(dict.get<word>("patch")),
    patchi_(owner.mesh().boundaryMesh().findPatchID(patchName_)),
    massFlowRate_(getPositive<scalar>(dict, "massFlowRate")),
    duration_(getPositive<scalar>(dict, "duration")),
    U0_(dict.getOrDefault<vector>("U0", Zero)),
    clearance_(dict.getCheckOrDefault<scalar>("clearance", 0.1*diameter_, scalarMinMax::ge(0))),
    maxAttempts_(dict.getCheckOrDefault<label>("maxAttempts", 50, labelMinMax::ge(1))),
    carry_(0),
    nDeferredTotal_(0)
{
    const polyBoundaryMesh& pbm = owner.mesh().boundaryMesh();
    if (patchi_ < 0)
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'patch' of injection model " << name << ": no patch "
            << patchName_ << "; valid patches: " << pbm.names()
            << exit(FatalIOError);
    }
    // triangles of the patch faces, gathered to every processor
    const polyPatch& pp = pbm[patchi_];
    const pointField& pts = owner.mesh().points();
    DynamicList<FixedList<point, 3>> tris;
    DynamicList<vector> normals;
    forAll(pp, facei)
    {
        const face& f = pp[facei];
        const point c = f.centre(pts);
        const vector n = -f.unitNormal(pts);
        forAll(f, k)
        {
            FixedList<point, 3> t;
            t[0] = c;
            t[1] = pts[f[k]];
            t[2] = pts[f.nextLabel(k)];
            tris.append(t);
            normals.append(n);
        }
    }
    List<List<FixedList<point, 3>>> allT(Pstream::nProcs());
    List<List<vector>> allN(Pstream::nProcs());
    allT[Pstream::myProcNo()] = tris;
    allN[Pstream::myProcNo()] = normals;
    Pstream::gatherList(allT);
    Pstream::scatterList(allT);
    Pstream::gatherList(allN);
    Pstream::scatterList(allN);
    tris_ = ListListOps::combine<List<FixedList<point, 3>>>(allT, accessOp<List<FixedList<point, 3>>>());
    triNormal_ = ListListOps::combine<List<vector>>(allN, accessOp<List<vector>>());
    cumArea_.setSize(tris_.size());
    scalar A = 0;
    forAll(tris_, k)
    {
        const FixedList<point, 3>& t = tris_[k];
        A += 0.5*mag((t[1] - t[0]) ^ (t[2] - t[0]));
        cumArea_[k] = A;
    }
    if (A <= 0)
    {
        FatalIOErrorInFunction(dict)
            << "Patch " << patchName_ << " of injection model " << name
            << " has no area" << exit(FatalIOError);
    }
    Info<< "    patch " << patchName_ << ": " << massFlowRate_ << " kg/s = "
        << massFlowRate_/chainMass() << " chains/s for " << duration_
        << " s" << endl;
}


void Foam::chainInjectionModels::patchFlowRate::inject(scalar t0, scalar t1)
{
    const scalar a = max(t0, SOI_), b = min(t1, SOI_ + duration_);
    if (b > a)
    {
        carry_ += massFlowRate_*(b - a)/chainMass();
    }
    if (carry_ < 1) return;

    reseed();
    segmentHash hash(length_ + diameter_ + clearance_, 0.5*diameter_);
    addExisting(hash);

    const label nDue = label(carry_);
    label nPlaced = 0;
    for (label k = 0; k < nDue; ++k)
    {
        bool ok = false;
        for (label att = 0; att < maxAttempts_ && !ok; ++att)
        {
            // random point on the patch
            const scalar r = uniform01()*cumArea_.last();
            label ti = 0;
            while (ti < cumArea_.size() - 1 && cumArea_[ti] < r) ++ti;
            scalar u = uniform01(), v = uniform01();
            if (u + v > 1) { u = 1 - u; v = 1 - v; }
            const FixedList<point, 3>& t = tris_[ti];
            point x = t[0] + u*(t[1] - t[0]) + v*(t[2] - t[0]);
            const vector n = triNormal_[ti];

            // orient, then push the chain inside: its lowest point along n
            // clears the patch by the radius and the clearance
            const std::vector<Vec3> axes = randomAxes();
            Chain c = makeChain(x, axes);
            scalar lowest = GREAT;
            const Vec3 nn(n.x(), n.y(), n.z());
            const Vec3 xx(x.x(), x.y(), owner_.twoD() ? owner_.zMid() : x.z());
            for (label s = 0; s < c.nSegments(); ++s)
            {
                lowest = min(lowest, nn.dot(c.segmentStart(s) - xx));
                lowest = min(lowest, nn.dot(c.segmentEnd(s) - xx));
            }
            x += (0.5*diameter_ + clearance_ - lowest)*n;
            c = makeChain(x, axes);
            if (hash.overlaps(c, clearance_)) continue;
            if (!fits(c, clearance_)) continue;
            c.setRigidVelocity(Vec3(U0_.x(), U0_.y(), U0_.z()), Vec3::Zero());
            if (!add(c)) continue;
            hash.add(c);
            ok = true;
        }
        if (!ok) break;     // no room now: the rest waits for the next step
        ++nPlaced;
    }
    carry_ -= nPlaced;
    if (nPlaced < nDue)
    {
        nDeferredTotal_ += nDue - nPlaced;
        Info<< "Injection model " << name_ << ": " << nDue - nPlaced
            << " chains deferred to the next step (no room at "
            << patchName_ << "; " << nDeferredTotal_ << " deferrals so far)"
            << endl;
    }
}

// ************************************************************************* //
