/*---------------------------------------------------------------------------*\
  chainFoam: chainInjectionModel
\*---------------------------------------------------------------------------*/

#include "chainInjectionModel.H"
#include "chainCloud.H"
#include "mathematicalConstants.H"
#include "vectorList.H"
#include "Pstream.H"

namespace Foam
{
    defineTypeNameAndDebug(chainInjectionModel, 0);
    defineRunTimeSelectionTable(chainInjectionModel, dictionary);
}

using namespace chainCore;


template<class T>
T Foam::chainInjectionModel::getPositive(const dictionary& d, const word& key) const
{
    const T v = d.get<T>(key);
    if (!(v > 0))
    {
        FatalIOErrorInFunction(d)
            << "Entry '" << key << "' of injection model " << name_
            << " must be positive, got " << v << exit(FatalIOError);
    }
    return v;
}

template Foam::scalar Foam::chainInjectionModel::getPositive<Foam::scalar>
(const dictionary&, const word&) const;
template Foam::label Foam::chainInjectionModel::getPositive<Foam::label>
(const dictionary&, const word&) const;


Foam::chainInjectionModel::chainInjectionModel
(
    const dictionary& dict,
    chainCloud& owner,
    const word& modelName
)
:
    owner_(owner),
    name_(modelName),
    dict_(dict),
    typeId_(dict.getOrDefault<label>("typeId", 0)),
    SOI_(dict.getOrDefault<scalar>("SOI", owner.mesh().time().startTime().value())),
    seed_(dict.getOrDefault<label>("seed", 1)),
    nSegments_(1),
    length_(0), diameter_(0), density_(0), stiffness_(0), damping_(0),
    maxJointAngle_(0)
{
    const dictionary& c = dict.subDict("chain");
    nSegments_ = getPositive<label>(c, "nSegments");
    length_ = getPositive<scalar>(c, "segmentLength");
    diameter_ = getPositive<scalar>(c, "diameter");
    density_ = getPositive<scalar>(c, "density");
    stiffness_ = c.getCheckOrDefault<scalar>("jointStiffness", 0, scalarMinMax::ge(0));
    damping_ = c.getCheckOrDefault<scalar>("jointDamping", 0, scalarMinMax::ge(0));
    maxJointAngle_ = c.getCheckOrDefault<scalar>
    (
        "maxJointAngle", 0, scalarMinMax(0, 180)
    )*constant::mathematical::pi/180;
    if (typeId_ < 0)
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'typeId' of injection model " << name_
            << " must be >= 0, got " << typeId_ << exit(FatalIOError);
    }
}


void Foam::chainInjectionModel::reseed(label stream)
{
    const label ti = owner_.mesh().time().timeIndex();
    std::seed_seq s{int(seed_), int(ti), int(stream), 20261213};
    rng_.seed(s);
}


Foam::scalar Foam::chainInjectionModel::uniform01()
{
    return std::uniform_real_distribution<double>(0, 1)(rng_);
}


Foam::scalar Foam::chainInjectionModel::chainMass() const
{
    return nSegments_*density_*constant::mathematical::pi/4
        *diameter_*diameter_*length_;
}


std::vector<Vec3> Foam::chainInjectionModel::randomAxes()
{
    const scalar twoPi = constant::mathematical::twoPi;
    std::vector<Vec3> axes(nSegments_);
    Vec3 t;
    if (owner_.twoD())
    {
        const scalar a = twoPi*uniform01();
        t = Vec3(std::cos(a), std::sin(a), 0);
    }
    else
    {
        const scalar z = 2*uniform01() - 1;
        const scalar a = twoPi*uniform01();
        const scalar s = std::sqrt(max(0.0, 1 - z*z));
        t = Vec3(s*std::cos(a), s*std::sin(a), z);
    }
    axes[0] = t;
    for (label i = 1; i < nSegments_; ++i)
    {
        const scalar bend = maxJointAngle_*(2*uniform01() - 1);
        Vec3 n;
        if (owner_.twoD())
        {
            n = Vec3::UnitZ();
        }
        else
        {
            Vec3 r(uniform01() - 0.5, uniform01() - 0.5, uniform01() - 0.5);
            n = t.cross(r);
            if (n.norm() < 1e-12) n = t.unitOrthogonal();
            n.normalize();
        }
        t = Eigen::AngleAxisd(bend, n)*t;
        axes[i] = t.normalized();
    }
    return axes;
}


Chain Foam::chainInjectionModel::makeChain
(
    const vector& x,
    const std::vector<Vec3>& axes
) const
{
    SegmentProperties sp;
    sp.length = length_;
    sp.diameter = diameter_;
    sp.density = density_;
    Chain c = Chain::uniform(owner_.dimension(), nSegments_, sp);
    JointProperties jp;
    jp.stiffness = stiffness_;
    jp.damping = damping_;
    c.setAllJoints(jp);
    const Vec3 xc(x.x(), x.y(), owner_.twoD() ? owner_.zMid() : x.z());
    c.setAxes(xc, axes);
    // move the mass centre onto x
    const Vec3 shift = xc - c.massCentre();
    c.setAxes(xc + shift, axes);
    return c;
}


Foam::label Foam::chainInjectionModel::pointOutside(const Chain& c, point& x) const
{
    // every segment end and centre in some cell of some processor
    const fvMesh& mesh = owner_.mesh();
    for (label i = 0; i < c.nSegments(); ++i)
    {
        for (const Vec3& y : {c.segmentStart(i), c.centre(i), c.segmentEnd(i)})
        {
            x = point(y.x(), y.y(), y.z());
            if (!returnReduce(mesh.findCell(x) >= 0, orOp<bool>())) return i;
        }
    }
    return -1;
}


bool Foam::chainInjectionModel::fits(const Chain& c, scalar clearance) const
{
    point x;
    if (pointOutside(c, x) >= 0) return false;

    // off the walls and flights of this processor
    bool clear = true;
    const auto& walls = owner_.system().walls();
    for (label i = 0; i < c.nSegments() && clear; ++i)
    {
        const Vec3 a0 = c.segmentStart(i), a1 = c.segmentEnd(i);
        const scalar r = c.segment(i).radius();
        for (const Wall& w : walls)
        {
            GeometricContact gc[2];
            if (w.contacts(a0, a1, r, clearance, owner_.dimension(), true, gc) > 0)
            {
                clear = false;
                break;
            }
        }
    }
    return returnReduce(clear, andOp<bool>());
}


long long Foam::chainInjectionModel::segmentHash::key
(
    long long i, long long j, long long k
) const
{
    return (i*73856093LL) ^ (j*19349663LL) ^ (k*83492791LL);
}


void Foam::chainInjectionModel::segmentHash::add(const Chain& c)
{
    for (label s = 0; s < c.nSegments(); ++s)
    {
        const Vec3& x = c.centre(s);
        const long long i = std::floor(x.x()/h_), j = std::floor(x.y()/h_),
            k = std::floor(x.z()/h_);
        cells_[key(i, j, k)].push_back({c.segmentStart(s), c.segmentEnd(s)});
    }
}


bool Foam::chainInjectionModel::segmentHash::overlaps
(
    const Chain& c,
    scalar clearance
) const
{
    for (label s = 0; s < c.nSegments(); ++s)
    {
        const Vec3& x = c.centre(s);
        const Vec3 a0 = c.segmentStart(s), a1 = c.segmentEnd(s);
        const scalar rA = c.segment(s).radius();
        const long long i0 = std::floor(x.x()/h_), j0 = std::floor(x.y()/h_),
            k0 = std::floor(x.z()/h_);
        for (long long i = i0 - 1; i <= i0 + 1; ++i)
        for (long long j = j0 - 1; j <= j0 + 1; ++j)
        for (long long k = k0 - 1; k <= k0 + 1; ++k)
        {
            auto it = cells_.find(key(i, j, k));
            if (it == cells_.end()) continue;
            for (const auto& seg : it->second)
            {
                const ClosestPoints cp = closestPoints(a0, a1, seg[0], seg[1]);
                if (cp.distance < rA + r_ + clearance) return true;
            }
        }
    }
    return false;
}


void Foam::chainInjectionModel::addExisting(segmentHash& h) const
{
    // gather every processor's chains so that all draw the same decisions
    DynamicList<vector> ends;
    for (const chainParcel& p : owner_)
    {
        const Chain c = p.makeChain(owner_.dimension());
        for (label s = 0; s < c.nSegments(); ++s)
        {
            const Vec3 a = c.segmentStart(s), b = c.segmentEnd(s);
            ends.append(vector(a.x(), a.y(), a.z()));
            ends.append(vector(b.x(), b.y(), b.z()));
        }
    }
    List<vectorList> all(Pstream::nProcs());
    all[Pstream::myProcNo()] = ends;
    Pstream::gatherList(all);
    Pstream::scatterList(all);
    SegmentProperties sp;
    for (const vectorList& e : all)
    {
        for (label k = 0; k + 1 < e.size(); k += 2)
        {
            // a one-segment chain per existing segment
            sp.length = max(mag(e[k + 1] - e[k]), 1e-12);
            sp.diameter = diameter_;
            sp.density = density_;
            Chain c = Chain::uniform(owner_.dimension(), 1, sp);
            const vector t = (e[k + 1] - e[k])/sp.length;
            c.setStraight
            (
                Vec3(e[k].x(), e[k].y(), e[k].z()),
                Vec3(t.x(), t.y(), t.z())
            );
            h.add(c);
        }
    }
}


bool Foam::chainInjectionModel::add(const Chain& c)
{
    return owner_.addChain(c, typeId_, name_);
}


Foam::autoPtr<Foam::chainInjectionModel> Foam::chainInjectionModel::New
(
    const dictionary& dict,
    chainCloud& owner,
    const word& modelName
)
{
    const word modelType(dict.get<word>("type"));

    Info<< "Selecting chain injection model " << modelType
        << " for " << modelName << endl;

    auto cstrIter = dictionaryConstructorTablePtr_->cfind(modelType);

    if (!cstrIter.found())
    {
        FatalIOErrorInLookup
        (
            dict,
            "chain injection model",
            modelType,
            *dictionaryConstructorTablePtr_
        ) << exit(FatalIOError);
    }

    return autoPtr<chainInjectionModel>(cstrIter()(dict, owner, modelName));
}

// ************************************************************************* //
