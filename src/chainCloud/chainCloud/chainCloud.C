/*---------------------------------------------------------------------------*\
  chainFoam: chainCloud
\*---------------------------------------------------------------------------*/

#include "chainCloud.H"
#include <cstring>
#include "localIOdictionary.H"
#include <tuple>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include "chainInjectionModel.H"
#include "chainCloudFunction.H"
#include "chainForceModel.H"
#include "wallPolyPatch.H"
#include "emptyPolyPatch.H"
#include "symmetryPolyPatch.H"
#include "symmetryPlanePolyPatch.H"
#include "wedgePolyPatch.H"
#include "cyclicPolyPatch.H"
#include "mathematicalConstants.H"
#include "OSspecific.H"
#include "fvMatrices.H"
#include "fvmSup.H"
#include "fvmLaplacian.H"
#include "fvcLaplacian.H"
#include "zeroGradientFvPatchFields.H"

namespace Foam
{
    defineTypeNameAndDebug(chainCloud, 0);
}

using namespace chainCore;

namespace
{
    Vec3 toVec3(const Foam::vector& v) { return Vec3(v.x(), v.y(), v.z()); }
    Foam::vector toVector(const Vec3& v) { return Foam::vector(v.x(), v.y(), v.z()); }

    // The chain core's number of each chain's first segment (the contact
    // memory's keys number the segments of all chains in order), and the
    // total last
    std::vector<uint64_t> firstSegments(const std::vector<Chain>& chains)
    {
        std::vector<uint64_t> first(chains.size() + 1, 0);
        for (size_t c = 0; c < chains.size(); ++c)
        {
            first[c + 1] = first[c] + uint64_t(chains[c].nSegments());
        }
        return first;
    }

    // Each segment's chain from the chains' first segments (firstSegments)
    std::vector<Foam::label> chainOfSegments(const std::vector<uint64_t>& first)
    {
        std::vector<Foam::label> of(static_cast<size_t>(first.back()), Foam::label(0));
        for (size_t c = 0; c + 1 < first.size(); ++c)
        {
            for (uint64_t s = first[c]; s < first[c + 1]; ++s) of[size_t(s)] = Foam::label(c);
        }
        return of;
    }

    // A memory entry handed over (chainCloud::sharedMemory): kind (0
    // speculative, 1 impact, 2 history), chain id and segment of a, chain
    // id and segment of b (-1 - the wall's index for a wall), feature,
    // value
    constexpr Foam::label memoryEntrySize = 9;

    // Values reduced over the processors together, each by its own
    // operation: one round of messages for the step's report, which took
    // some thirty (labels as scalars, exact; a sum combines the
    // processors' values in the order a reduction of it alone does, so
    // every value is the same to the bit)
    class reductions
    {
        Foam::DynamicList<Foam::scalar> v_;
        Foam::DynamicList<char> op_;      // 0 sum, 1 min, 2 max
        Foam::label add(const Foam::scalar x, const char op)
        {
            v_.append(x);
            op_.append(op);
            return v_.size() - 1;
        }
    public:
        Foam::label sum(const Foam::scalar x) { return add(x, 0); }
        Foam::label min(const Foam::scalar x) { return add(x, 1); }
        Foam::label max(const Foam::scalar x) { return add(x, 2); }
        //- The smallest and the largest of x: their indices
        struct range { Foam::label min = -1, max = -1; };
        range minMax(const Foam::scalar x)
        {
            range r;
            r.min = min(x);
            r.max = max(x);
            return r;
        }
        void reduce()
        {
            if (!Foam::Pstream::parRun()) return;
            const Foam::List<char> op(op_);
            Foam::scalarList v(v_);
            Foam::reduce
            (
                v,
                [&op](const Foam::scalarList& a, const Foam::scalarList& b)
                {
                    Foam::scalarList c(a);
                    forAll(c, i)
                    {
                        c[i] = (op[i] == 0) ? a[i] + b[i]
                             : (op[i] == 1) ? Foam::min(a[i], b[i])
                             : Foam::max(a[i], b[i]);
                    }
                    return c;
                }
            );
            v_ = v;
        }
        Foam::scalar operator[](const Foam::label i) const { return v_[i]; }
        Foam::label label(const Foam::label i) const { return Foam::label(v_[i]); }
    };
}


// * * * * * * * * * * * * * * * Private Functions * * * * * * * * * * * * * //

void Foam::chainCloud::readParameters()
{
    const dictionary& d = dict_.subDict("chainDynamics");

    params_.dim = dim_;
    params_.gravity = toVec3(g_);

    // contact model: check the name here so the error names the file
    const word model(d.getOrDefault<word>("contactModel", "impulse"));
    wordList valid;
    for (const std::string& s : ContactModel::types()) valid.append(word(s));
    if (!valid.found(model))
    {
        FatalIOErrorInFunction(d)
            << "Unknown contactModel '" << model << "'" << nl
            << "    Valid contact models: " << valid << exit(FatalIOError);
    }
    params_.contactModel = model;
    Info<< "Selecting chain contact model " << model << endl;

    ContactParameters& c = params_.contact;
    c.restitution = d.getCheck<scalar>("restitution", scalarMinMax(0, 1));
    c.friction = d.getCheck<scalar>("friction", scalarMinMax::ge(0));
    c.restitutionThreshold = d.getCheckOrDefault<scalar>
        ("restitutionThreshold", c.restitutionThreshold, scalarMinMax::ge(0));
    c.recoverySpeed = d.getCheckOrDefault<scalar>
        ("recoverySpeed", c.recoverySpeed, scalarMinMax::ge(0));
    if (model == "linearSpringDashpot")
    {
        c.stiffness = d.getCheck<scalar>("stiffness", scalarMinMax::ge(SMALL));
        c.tangentialStiffnessRatio = d.getCheckOrDefault<scalar>
            ("tangentialStiffnessRatio", c.tangentialStiffnessRatio, scalarMinMax::ge(0));
    }
    if (model == "hertzMindlin")
    {
        c.youngsModulus = d.getCheck<scalar>("youngsModulus", scalarMinMax::ge(SMALL));
        c.poissonsRatio = d.getCheck<scalar>("poissonsRatio", scalarMinMax(0, 0.5));
        c.maxImpactVelocity = d.getCheckOrDefault<scalar>
            ("maxImpactVelocity", c.maxImpactVelocity, scalarMinMax::ge(SMALL));
    }

    maxSubSteps_ = d.getCheckOrDefault<label>("maxSubSteps", 100000, labelMinMax::ge(1));
    {
        // the impulse solver: projected Gauss-Seidel, or its sweeps with a
        // conjugate gradient step after each (with parallelContacts once
        // every island is swept by pgs: its sweeps go in step with the
        // other processors')
        wordList solvers;
        for (const std::string& s : SystemParameters::solvers()) solvers.append(word(s));
        const word solver(d.getOrDefault<word>("solver", "pgs"));
        if (!solvers.found(solver))
        {
            FatalIOErrorInFunction(d)
                << "Unknown solver '" << solver << "'" << nl
                << "    Valid choices: " << solvers << exit(FatalIOError);
        }
        params_.solver = solver;
    }
    params_.maxIterations = d.getCheckOrDefault<label>
        ("maxIterations", params_.maxIterations, labelMinMax::ge(1));
    params_.tolerance = d.getCheckOrDefault<scalar>
        ("tolerance", params_.tolerance, scalarMinMax::ge(0));
    params_.exactImpactTiming = d.getOrDefault<bool>
        ("exactImpactTiming", params_.exactImpactTiming);
    params_.maxImpactCuts = d.getCheckOrDefault<label>
        ("maxImpactCuts", params_.maxImpactCuts, labelMinMax::ge(0));
    // (the contacts are the same at any margin: only how often the
    // candidates are searched for changes)
    params_.searchMarginMax = d.getCheckOrDefault<scalar>
        ("searchMarginMax", params_.searchMarginMax, scalarMinMax(1, 10));
    params_.maxStep = d.getCheckOrDefault<scalar>
        ("maxStep", params_.maxStep, scalarMinMax::ge(SMALL));
    params_.motionFraction = d.getCheckOrDefault<scalar>
        ("motionFraction", params_.motionFraction, scalarMinMax(SMALL, 4));
    params_.springFraction = d.getCheckOrDefault<scalar>
        ("springFraction", params_.springFraction, scalarMinMax(SMALL, 1));
    params_.softFraction = d.getCheckOrDefault<scalar>
        ("softFraction", params_.softFraction, scalarMinMax(SMALL, 0.5));
    params_.selfContact = d.getOrDefault<bool>("selfContact", params_.selfContact);

    // parallel runs: who resolves a contact between processors' chains
    {
        const bool canOnce = model == "impulse" && !params_.exactImpactTiming;
        const wordList ways({"bothSides", "once"});
        const word way(d.getOrDefault<word>("parallelContacts", "bothSides"));
        if (!ways.found(way))
        {
            FatalIOErrorInFunction(d)
                << "Unknown parallelContacts '" << way << "'" << nl
                << "    Valid choices: " << ways << exit(FatalIOError);
        }
        if (way == "once" && !canOnce)
        {
            FatalIOErrorInFunction(d)
                << "parallelContacts once needs contactModel impulse without "
                << "exactImpactTiming (" << model << " here): use bothSides"
                << exit(FatalIOError);
        }
        contactsOnce_ = (way == "once");

        // lending chains to the less busy neighbour each step
        const wordList bys({"none", "work", "coreTime"});
        lendBy_ = d.getOrDefault<word>("lendChains", "none");
        if (!bys.found(lendBy_))
        {
            FatalIOErrorInFunction(d)
                << "Unknown lendChains '" << lendBy_ << "'" << nl
                << "    Valid choices: " << bys << exit(FatalIOError);
        }
        lendGain_ = d.getCheckOrDefault<scalar>("lendGain", 0.5, scalarMinMax(SMALL, 1));

        // which chains go to a neighbour as its ghosts
        const wordList reaches({"boundary", "chains"});
        const word reach(d.getOrDefault<word>("haloReach", "boundary"));
        if (!reaches.found(reach))
        {
            FatalIOErrorInFunction(d)
                << "Unknown haloReach '" << reach << "'" << nl
                << "    Valid choices: " << reaches << exit(FatalIOError);
        }
        haloChains_ = (reach == "chains");
        if (Pstream::parRun())
        {
            Info<< "Ghosts: "
                << (haloChains_ ? "the chains that can meet one the neighbour advances (haloReach chains)" : "every chain within reach of the boundary (haloReach boundary)")
                << nl
                << "Contacts between processors' chains resolved "
                << (contactsOnce_ ? "once (parallelContacts once)" : "on both sides (parallelContacts bothSides)")
                << endl;
        }
    }

    try
    {
        params_.check();
    }
    catch (const InputError& e)
    {
        FatalIOErrorInFunction(d) << e.what() << exit(FatalIOError);
    }
}


Foam::chainCloud::wallMotion Foam::chainCloud::motion(const word& patchName) const
{
    wallMotion m;
    if (!dict_.found("walls")) return m;
    const dictionary& walls = dict_.subDict("walls");
    if (!walls.found(patchName)) return m;
    const dictionary& d = walls.subDict(patchName);
    m.type = d.get<word>("type");
    if (m.type == "fixed")
    {}
    else if (m.type == "rotating")
    {
        m.origin = d.get<vector>("origin");
        m.axis = d.get<vector>("axis");
        if (mag(m.axis) < SMALL)
        {
            FatalIOErrorInFunction(d)
                << "Entry 'axis' of wall " << patchName << " is zero"
                << exit(FatalIOError);
        }
        m.axis /= mag(m.axis);
        if (d.found("rpm") == d.found("omega"))
        {
            FatalIOErrorInFunction(d)
                << "Wall " << patchName << ": give exactly one of 'omega' "
                << "[rad/s] and 'rpm'" << exit(FatalIOError);
        }
        m.omega = d.found("omega")
            ? d.get<scalar>("omega")
            : d.get<scalar>("rpm")*constant::mathematical::twoPi/60;
        m.startTime = d.getOrDefault<scalar>("startTime", 0);
    }
    else if (m.type == "translating")
    {
        m.U = d.get<vector>("U");
        m.startTime = d.getOrDefault<scalar>("startTime", 0);
    }
    else
    {
        FatalIOErrorInFunction(d)
            << "Unknown wall motion type '" << m.type << "' for wall "
            << patchName << nl << "    Valid types: 3(fixed rotating translating)"
            << exit(FatalIOError);
    }
    return m;
}


Foam::vector Foam::chainCloud::wallVelocity
(
    const wallMotion& m,
    const vector& x,
    scalar t
) const
{
    if (t < m.startTime - SMALL) return Zero;
    if (m.type == "rotating") return (m.omega*m.axis) ^ (x - m.origin);
    if (m.type == "translating") return m.U;
    return Zero;
}


void Foam::chainCloud::buildWalls()
{
    const polyBoundaryMesh& pbm = mesh_.boundaryMesh();
    const pointField& pts = mesh_.points();

    // listed walls must exist and be wall patches
    if (dict_.found("walls"))
    {
        const dictionary& walls = dict_.subDict("walls");
        for (const word& key : walls.toc())
        {
            const label patchi = pbm.findPatchID(key);
            if (patchi < 0 || !isA<wallPolyPatch>(pbm[patchi]))
            {
                wordList wallNames;
                forAll(pbm, i)
                {
                    if (isA<wallPolyPatch>(pbm[i])) wallNames.append(pbm[i].name());
                }
                FatalIOErrorInFunction(walls)
                    << "Entry '" << key << "' in walls is not a wall patch"
                    << nl << "    Valid wall patches: " << wallNames
                    << exit(FatalIOError);
            }
        }
    }

    patchWalls_.setSize(pbm.size());
    patchWallFaces_.setSize(pbm.size());
    forAll(pbm, patchi)
    {
        const polyPatch& pp = pbm[patchi];
        if (!isWall(patchi)) continue;
        wallPatches_.append(patchi);
        motions_.insert(pp.name(), motion(pp.name()));
        forAll(pp, facei)
        {
            Wall w;
            if (!faceWall(pp, facei, pts, w)) continue;
            w.tag = patchi;
            // placed in the canonical order by shareWalls
            patchWalls_[patchi].append(-1);
            localWalls_.push_back(w);
            patchWallFaces_[patchi].append(facei);
        }
    }
    shareWalls(true);
}


void Foam::chainCloud::shareWalls(const bool first)
{
    // The chain core holds the wall faces in one canonical order, patch by
    // patch and by their first vertex, whatever the decomposition: the
    // contacts of a chain on a wall, and so its motion, do not depend on
    // the processor that owns it. In parallel every processor holds every
    // wall face (a chain near a processor boundary touches faces on the
    // other side of it): patchWalls_ lists a patch's own faces first (in
    // patchWallFaces_ order), then the others' (in processor order).
    const label me = Pstream::myProcNo();
    const bool par = Pstream::parRun();
    if (!first && !par) return;
    size_t nextLocal = 0;
    if (first) remoteWalls_.setSize(mesh_.boundaryMesh().size());
    for (const label patchi : wallPatches_)
    {
        const label nLocal = patchWallFaces_[patchi].size();
        List<scalarList> all(Pstream::nProcs());
        DynamicList<scalar> mine;
        for (label k = 0; k < nLocal; ++k)
        {
            const Wall& w = first
              ? localWalls_[nextLocal + k]
              : system_.walls()[patchWalls_[patchi][k]];
            mine.append(w.vertices().size());
            for (const Vec3& v : w.vertices()) { mine.append(v.x()); mine.append(v.y()); mine.append(v.z()); }
            for (const Vec3* v : {&w.normal(), &w.linearVelocity(), &w.angularVelocity(), &w.rotationCentre()})
            {
                mine.append(v->x()); mine.append(v->y()); mine.append(v->z());
            }
            mine.append(w.moves() ? 1 : 0);
        }
        all[me].transfer(mine);
        if (par)
        {
            Pstream::gatherList(all);
            Pstream::scatterList(all);
        }
        // decode: (processor, index there, wall)
        struct Entry { label proc, k; Wall w; };
        std::vector<Entry> es;
        forAll(all, proci)
        {
            const scalarList& d = all[proci];
            label i = 0, k = 0;
            while (i < d.size())
            {
                const label nv = label(d[i++]);
                std::vector<Vec3> verts(nv);
                for (Vec3& v : verts) { v = Vec3(d[i], d[i + 1], d[i + 2]); i += 3; }
                Vec3 vec[4];
                for (Vec3& v : vec) { v = Vec3(d[i], d[i + 1], d[i + 2]); i += 3; }
                const bool moves = d[i++] != 0;
                Wall w = Wall::face(verts, vec[0]);
                w.setMotion(vec[1], vec[2], vec[3], moves);
                w.tag = patchi;
                es.push_back({proci, k++, w});
            }
        }
        if (first)
        {
            std::vector<size_t> order(es.size());
            for (size_t k = 0; k < es.size(); ++k) order[k] = k;
            auto key = [&](size_t k)
            {
                const Vec3& v = es[k].w.vertices()[0];
                return std::make_tuple(v.x(), v.y(), v.z(), es[k].proc, es[k].k);
            };
            std::sort
            (
                order.begin(), order.end(),
                [&](size_t a, size_t b) { return key(a) < key(b); }
            );
            // remote faces: their wall index in (processor, index) order
            std::vector<label> index(es.size(), -1);
            for (const size_t k : order) index[k] = system_.addWall(es[k].w);
            DynamicList<label>& remote = remoteWalls_[patchi];
            forAll(es, k)
            {
                if (es[k].proc == me)
                {
                    patchWalls_[patchi][es[k].k] = index[k];
                }
                else
                {
                    remote.append(index[k]);
                    patchWalls_[patchi].append(index[k]);
                }
            }
        }
        else
        {
            label r = 0;
            for (const Entry& e : es)
            {
                if (e.proc != me) system_.setWall(remoteWalls_[patchi][r++], e.w);
            }
        }
        nextLocal += nLocal;
    }
    localWalls_.clear();
}


bool Foam::chainCloud::faceWall
(
    const polyPatch& pp,
    const label facei,
    const pointField& pts,
    chainCore::Wall& w
) const
{
    const face& f = pp[facei];
    const vector n = -f.unitNormal(pts);   // into the domain
    std::vector<Vec3> verts;
    if (twoD())
    {
        // the face's trace in the chains' plane: its two extreme points
        // projected onto z = zMid
        label a = 0, b = 0;
        scalar best = -1;
        forAll(f, i)
        {
            forAll(f, j)
            {
                vector dv = pts[f[i]] - pts[f[j]];
                dv.z() = 0;
                if (magSqr(dv) > best) { best = magSqr(dv); a = i; b = j; }
            }
        }
        if (best <= 0) return false;        // a face parallel to the plane
        Vec3 pa = toVec3(pts[f[a]]), pb = toVec3(pts[f[b]]);
        pa.z() = pb.z() = zMid_;
        verts = {pa, pb};
    }
    else
    {
        forAll(f, i) verts.push_back(toVec3(pts[f[i]]));
    }
    Vec3 nn = toVec3(n);
    if (twoD()) { nn.z() = 0; }
    if (nn.norm() < SMALL) return false;
    w = Wall::face(verts, nn);
    return true;
}


void Foam::chainCloud::moveWalls(scalar dt)
{
    // moving mesh: wall faces at their new place, moving with the mesh
    // (the velocity of each face centre over the step) plus any motion
    // given in walls
    const polyBoundaryMesh& pbm = mesh_.boundaryMesh();
    const pointField& pts = mesh_.points();
    const pointField& old = mesh_.oldPoints();
    const scalar t = mesh_.time().value() - dt;
    for (const label patchi : wallPatches_)
    {
        const polyPatch& pp = pbm[patchi];
        const wallMotion& m = motions_[pp.name()];
        const bool on = t >= m.startTime - SMALL;
        forAll(patchWallFaces_[patchi], k)
        {
            const label facei = patchWallFaces_[patchi][k];
            Wall w;
            if (!faceWall(pp, facei, pts, w)) continue;
            const face& f = pp[facei];
            vector V = (f.centre(pts) - f.centre(old))/dt;
            if (twoD()) V.z() = 0;
            vector Omega = Zero, C = Zero;
            if (on && m.type == "rotating") { Omega = m.omega*m.axis; C = m.origin; }
            if (on && m.type == "translating") V += m.U;
            // v(x) = V + Omega x (x - C) with the mesh velocity at the face
            // centre: shift the centre of rotation term accordingly
            w.setMotion(toVec3(V), toVec3(Omega), toVec3(C), false);
            w.tag = patchi;
            system_.setWall(patchWalls_[patchi][k], w);
        }
    }
    shareWalls(false);
}


void Foam::chainCloud::buildPeriodic()
{
    // translational cyclic pairs: the chain core sees across them
    for (const polyPatch& pp : mesh_.boundaryMesh())
    {
        if (!isA<cyclicPolyPatch>(pp)) continue;
        const cyclicPolyPatch& cpp = refCast<const cyclicPolyPatch>(pp);
        if (!cpp.owner()) continue;
        // (its transform: from its faces, or in parallel, where the pair
        // is split among processors and this one holds none of its faces,
        // from the processorCyclic patches that refer to it; a processor
        // with neither has none)
        const bool known =
            cpp.size() || cpp.separation().size() || cpp.forwardT().size();
        if (known && !cpp.separated() && !cpp.parallel())
        {
            FatalErrorInFunction
                << "Cyclic patch " << cpp.name() << ": only translational "
                << "cyclics are supported by " << name() << exit(FatalError);
        }
        vector shift =
            (cpp.separated() && cpp.separation().size()) ? cpp.separation()[0] : Zero;
        reduce(shift, maxMagSqrOp<vector>());
        if (magSqr(shift) == 0) continue;
        // the domain's extent along the shift, from the mesh points
        const vector n = shift/mag(shift);
        scalar lo = GREAT;
        for (const point& x : mesh_.points()) lo = min(lo, x & n);
        reduce(lo, minOp<scalar>());
        system_.addPeriodic(toVec3(shift), toVec3(lo*n));
        Info<< "    periodic across " << cpp.name() << " and "
            << cpp.neighbPatchName() << ": shift " << shift << endl;
    }
}


void Foam::chainCloud::buildFlights()
{
    if (!dict_.found("flights")) return;
    const dictionary& d = dict_.subDict("flights");
    flightWall_ = d.get<word>("wall");
    if (!motions_.found(flightWall_) || motions_[flightWall_].type != "rotating")
    {
        FatalIOErrorInFunction(d)
            << "Entry 'wall' of flights: '" << flightWall_ << "' must be a "
            << "wall patch with a rotating motion in 'walls'"
            << exit(FatalIOError);
    }
    const wallMotion& m = motions_[flightWall_];
    const label n = d.getCheck<label>("number", labelMinMax::ge(1));
    flightHeight_ = d.getCheck<scalar>("height", scalarMinMax::ge(SMALL));
    const scalar a0 = d.getOrDefault<scalar>("angle", 0)*constant::mathematical::pi/180;

    // radius: mean distance of the wall's face centres from the axis
    const label patchi = mesh_.boundaryMesh().findPatchID(flightWall_);
    const polyPatch& pp = mesh_.boundaryMesh()[patchi];
    scalar rs = 0, zmin = GREAT, zmax = -GREAT;
    label nf = pp.size();
    forAll(pp, facei)
    {
        const vector r = pp.faceCentres()[facei] - m.origin;
        rs += mag(r - (r & m.axis)*m.axis);
    }
    forAll(pp.localPoints(), i)
    {
        const scalar z = (pp.localPoints()[i] - m.origin) & m.axis;
        zmin = min(zmin, z);
        zmax = max(zmax, z);
    }
    reduce(rs, sumOp<scalar>());
    reduce(nf, sumOp<label>());
    reduce(zmin, minOp<scalar>());
    reduce(zmax, maxOp<scalar>());
    flightRadius_ = rs/max(nf, 1);
    flightZmin_ = zmin;
    flightZmax_ = zmax;
    if (flightHeight_ >= flightRadius_)
    {
        FatalIOErrorInFunction(d)
            << "Entry 'height' of flights (" << flightHeight_
            << ") must be below the drum radius " << flightRadius_
            << exit(FatalIOError);
    }
    flightAngle_.setSize(n);
    for (label k = 0; k < n; ++k)
    {
        flightAngle_[k] = a0 + k*constant::mathematical::twoPi/n;
        Wall w = Wall::face({Vec3::Zero(), Vec3::UnitX()}, Vec3::UnitY());
        w.tag = -1 - k;
        flightWalls_.append(system_.addWall(w));
    }
    Info<< "    " << n << " flights of height " << flightHeight_
        << " m on wall " << flightWall_ << " (radius " << flightRadius_
        << " m)" << endl;
}


void Foam::chainCloud::updateWalls(scalar t)
{
    // the time on a grid of a millionth of the time step: a run restarted
    // from a written time reads its time from the directory's name (0.75)
    // where the run it continues summed its steps (0.75000000000000056),
    // and flights placed at angles differing in their last bits made the
    // dense bed's solver part after one step (its stopping test is not
    // continuous); the grid puts both at the same angle (at most
    // omega x 1e-6 dt/2 off the exact one)
    {
        const scalar q = 1e-6*mesh_.time().deltaTValue();
        if (q > 0) t = std::round(t/q)*q;
    }
    const bool meshMoves = mesh_.moving() && mesh_.time().timeIndex() > 0;
    // moving patches: velocity fields at this step
    for (const label patchi : wallPatches_)
    {
        const wallMotion& m = motions_[mesh_.boundaryMesh()[patchi].name()];
        if (m.type == "fixed" || meshMoves) continue;
        const bool on = t >= m.startTime - SMALL;
        for (const label k : patchWalls_[patchi])
        {
            Wall& w = system_.walls()[k];
            if (m.type == "rotating")
            {
                w.setMotion
                (
                    Vec3::Zero(), on ? toVec3(m.omega*m.axis) : Vec3::Zero(),
                    toVec3(m.origin), false
                );
            }
            else
            {
                w.setMotion
                (
                    on ? toVec3(m.U) : Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), false
                );
            }
        }
    }

    // flights: placed at their angle at time t (no drift over many steps)
    if (flightWalls_.empty()) return;
    const wallMotion& m = motions_[flightWall_];
    const scalar turned = m.omega*max(t - m.startTime, 0.0);
    const bool on = t >= m.startTime - SMALL;
    // a basis (e1, e2) normal to the axis
    vector e1 = (mag(m.axis.x()) < 0.9) ? vector(1, 0, 0) : vector(0, 1, 0);
    e1 -= (e1 & m.axis)*m.axis;
    e1 /= mag(e1);
    const vector e2 = m.axis ^ e1;
    forAll(flightWalls_, k)
    {
        const scalar a = flightAngle_[k] + turned;
        const vector er = std::cos(a)*e1 + std::sin(a)*e2;
        const vector et = m.axis ^ er;
        std::vector<Vec3> verts;
        if (twoD())
        {
            vector p0 = m.origin + flightRadius_*er;
            vector p1 = m.origin + (flightRadius_ - flightHeight_)*er;
            p0.z() = p1.z() = zMid_;
            verts = {toVec3(p0), toVec3(p1)};
        }
        else
        {
            const vector z0 = flightZmin_*m.axis, z1 = flightZmax_*m.axis;
            verts =
            {
                toVec3(m.origin + z0 + flightRadius_*er),
                toVec3(m.origin + z0 + (flightRadius_ - flightHeight_)*er),
                toVec3(m.origin + z1 + (flightRadius_ - flightHeight_)*er),
                toVec3(m.origin + z1 + flightRadius_*er)
            };
        }
        Wall w = Wall::face(verts, toVec3(et));
        w.setTwoSided(true);
        w.setMotion
        (
            Vec3::Zero(), on ? toVec3(m.omega*m.axis) : Vec3::Zero(),
            toVec3(m.origin), on
        );
        w.tag = -1 - k;
        system_.setWall(flightWalls_[k], w);
    }
}


bool Foam::chainCloud::isWall(const label patchi) const
{
    return isA<wallPolyPatch>(mesh_.boundaryMesh()[patchi])
        || (rebound_.size() && rebound_[patchi]);
}


Foam::label Foam::chainCloud::findCell(const Vec3& xv, const label chaini) const
{
    return findCellNear(xv, chainCell(chaini));
}


Foam::label Foam::chainCloud::chainCell(const label chaini) const
{
    return chaini >= 0 && chaini < chainCells_.size() ? chainCells_[chaini] : -1;
}


Foam::label Foam::chainCloud::inCellOrNeighbours
(
    const point& x,
    const label celli
) const
{
    if (mesh_.pointInCell(x, celli, polyMesh::FACE_PLANES)) return celli;
    for (const label nbr : mesh_.cellCells()[celli])
    {
        if (mesh_.pointInCell(x, nbr, polyMesh::FACE_PLANES)) return nbr;
    }
    return -1;
}


Foam::label Foam::chainCloud::findCell
(
    const Vec3& xv,
    const label chaini,
    const label nearby
) const
{
    const point x = meshPoint(xv);
    if (nearby >= 0)
    {
        const label celli = inCellOrNeighbours(x, nearby);
        if (celli >= 0) return celli;
    }
    return findCellAt(x, chainCell(chaini));
}


Foam::point Foam::chainCloud::meshPoint(const Vec3& xv) const
{
    point x(xv.x(), xv.y(), xv.z());
    if (twoD()) x.z() = zMid_;
    if (system_.nPeriodic())
    {
        // a point beyond a periodic pair, back into the domain
        const Vec3 w = system_.wrap(Vec3(x.x(), x.y(), x.z()));
        x = point(w.x(), w.y(), w.z());
    }
    return x;
}


Foam::label Foam::chainCloud::findCellNear(const Vec3& xv, const label hint) const
{
    return findCellAt(meshPoint(xv), hint);
}


Foam::label Foam::chainCloud::findCellAt(const point& x, const label hint) const
{
    if (hint >= 0)
    {
        // the cell of the mass centre, its face neighbours, theirs
        const label celli = inCellOrNeighbours(x, hint);
        if (celli >= 0) return celli;
        const labelListList& cc = mesh_.cellCells();
        for (const label nbr : cc[hint])
        {
            for (const label nbr2 : cc[nbr])
            {
                if (nbr2 != hint && mesh_.pointInCell(x, nbr2, polyMesh::FACE_PLANES))
                {
                    return nbr2;
                }
            }
        }
    }
    const label celli = mesh_.findCell(x, polyMesh::CELL_TETS);
    return celli >= 0 ? celli : hint;
}


Foam::scalar Foam::chainCloud::cellSize(const label celli) const
{
    // the edge of a cube (3D) or of a square of the slab's depth (2D) of
    // the cell's volume
    const scalar V = mesh_.V()[celli];
    if (!twoD()) return std::cbrt(V);
    return std::sqrt(V/(mesh_.bounds().max().z() - mesh_.bounds().min().z()));
}


void Foam::chainCloud::readCoupling()
{
    if (!coupled()) return;
    const dictionary& d = dict_.subDict("coupling");
    alphacMin_ = d.getCheck<scalar>
    (
        "voidFractionFloor",
        scalarMinMax(SMALL, 1 - SMALL)
    );
    maxClippedFraction_ = d.getCheckOrDefault<scalar>
    (
        "maxClippedFraction", 0.01, scalarMinMax(0, 1)
    );
    smoothingLength_ = d.getCheckOrDefault<scalar>
    (
        "smoothingLength", 0, scalarMinMax::ge(0)
    );
    maxSegmentCells_ = d.getCheckOrDefault<scalar>
    (
        "maxSegmentCells", 3, scalarMinMax::ge(SMALL)
    );
    alphap_.reset
    (
        new volScalarField
        (
            IOobject
            (
                "alpha." + name(),
                mesh_.time().timeName(),
                mesh_,
                IOobject::NO_READ,
                IOobject::AUTO_WRITE
            ),
            mesh_,
            dimensionedScalar(dimless, Zero),
            zeroGradientFvPatchScalarField::typeName
        )
    );
    UTrans_.setSize(mesh_.nCells(), Zero);
    UCoeff_.setSize(mesh_.nCells(), Zero);
}


void Foam::chainCloud::applyForces()
{
    // the owned chains; the ghosts take their owners' loads (chainHalo)
    std::vector<Chain>& chains = system_.chains();
    for (label ci = 0; ci < nCoreOwned_; ++ci)
    {
        Chain& c = chains[ci];
        std::vector<Vec3>& F = c.externalForce();
        std::vector<Vec3>& T = c.externalTorque();
        for (auto& f : F) f.setZero();
        for (auto& x : T) x.setZero();
        for (chainForceModel& m : forces_) m.addForces(label(ci), c, F, T);
    }
    tauForces_ = GREAT;
    for (const chainForceModel& m : forces_)
    {
        tauForces_ = min(tauForces_, m.relaxationTime());
    }
}


void Foam::chainCloud::transferMomentum(const scalar h)
{
    // chain by chain, each model's in turn (the order the sums take)
    for (label ci = 0; ci < nCoreOwned_; ++ci)
    {
        for (chainForceModel& m : forces_) m.transfer(ci, h);
    }
}


void Foam::chainCloud::depositVolume()
{
    // each segment's volume spread over the cells its axis crosses: n
    // equal shares at the midpoints of n equal parts of the axis, n >=
    // 2 L/dx + 1 with dx the size of the cell of the mass centre
    scalarField& a = alphap_->primitiveFieldRef();
    a = 0;
    const scalarField& V = mesh_.V();
    segmentVolume_ = 0;
    label k = 0;
    chainCells_.setSize(size());
    for (const chainParcel& p : *this) chainCells_[k++] = p.cell();
    k = 0;
    // (each parcel's chain made in one chain's storage)
    std::unique_ptr<Chain> made;
    for (const chainParcel& p : *this)
    {
        if (made) p.makeChain(dim_, *made);
        else made.reset(new Chain(p.makeChain(dim_)));
        const Chain& c = *made;
        const label hint = p.cell();
        const scalar dx = cellSize(hint);
        // (each point tried first in the cell of the one before, half a
        // cell or less away)
        label last = -1;
        for (int i = 0; i < c.nSegments(); ++i)
        {
            const SegmentProperties& sp = c.segment(i);
            const int n = max(2, int(std::ceil(2*sp.length/dx)) + 1);
            const scalar share = sp.volume()/n;
            segmentVolume_ += sp.volume();
            for (int j = 0; j < n; ++j)
            {
                const Vec3 x = c.centre(i) + ((j + 0.5)/n - 0.5)*sp.length*c.axis(i);
                last = findCell(x, k, last);
                a[last] += share;
            }
        }
        ++k;
    }
    a /= V;
    alphap_->correctBoundaryConditions();
    smooth(*alphap_);
    reduce(segmentVolume_, sumOp<scalar>());
    clippedVolume_ = gSum(max(a - (1 - alphacMin_), scalar(0))*V);
    if (clippedVolume_ > maxClippedFraction_*max(segmentVolume_, VSMALL))
    {
        FatalErrorInFunction
            << "Time " << mesh_.time().timeName() << ": the solids volume "
            << "fraction exceeds 1 - voidFractionFloor (" << 1 - alphacMin_
            << ") so that " << clippedVolume_ << " m^3 ("
            << 100*clippedVolume_/max(segmentVolume_, VSMALL) << " %) of the "
            << segmentVolume_ << " m^3 of segments would be clipped, more "
            << "than maxClippedFraction " << maxClippedFraction_ << " in "
            << dict_.name() << nl << "    Lower voidFractionFloor, refine "
            << "less, or set smoothingLength" << exit(FatalError);
    }
}


template<class Type>
void Foam::chainCloud::smooth
(
    GeometricField<Type, fvPatchField, volMesh>& f
) const
{
    // one implicit diffusion step (f - f0) = (l^2/2) lap(f): conservative
    // with zero-gradient walls, a Gaussian kernel of width ~ l (Sun & Xiao
    // 2015, Int. J. Multiphase Flow 72 233)
    if (smoothingLength_ <= 0) return;
    const dimensionedScalar one("invArea", dimless/dimArea, 1.0);
    fvMatrix<Type> eq
    (
        fvm::Sp(one, f)
      - fvm::laplacian(dimensionedScalar("D", dimless, sqr(smoothingLength_)/2), f)
     ==
        one*f
    );
    eq.solve();
}


Foam::tmp<Foam::fvVectorMatrix> Foam::chainCloud::SU(volVectorField& U) const
{
    const dimensionedScalar Dt(mesh_.time().deltaT());
    // momentum and coefficient per volume, smoothed like the solids
    // fraction (the reaction of a fibre spreads over the gas around it)
    volScalarField K
    (
        IOobject("UCoeff", mesh_.time().timeName(), mesh_),
        mesh_,
        dimensionedScalar("zero", dimMass/dimVolume, 0.0),
        zeroGradientFvPatchScalarField::typeName
    );
    volVectorField I
    (
        IOobject("UTrans", mesh_.time().timeName(), mesh_),
        mesh_,
        dimensionedVector("zero", dimMass*dimVelocity/dimVolume, Zero),
        zeroGradientFvPatchVectorField::typeName
    );
    K.primitiveFieldRef() = UCoeff_/mesh_.V().field();
    I.primitiveFieldRef() = UTrans_/mesh_.V().field();
    K.correctBoundaryConditions();
    I.correctBoundaryConditions();
    smooth(K);
    smooth(I);
    return
        I()/Dt
      - fvm::Sp(K()/Dt, U)
      + K()/Dt*U;
}


Foam::wordList Foam::chainCloud::exitPatchNames() const
{
    wordList names;
    for (const polyPatch& pp : mesh_.boundaryMesh())
    {
        if
        (
            pp.coupled() || isWall(pp.index()) || isA<emptyPolyPatch>(pp)
         || isA<symmetryPolyPatch>(pp) || isA<symmetryPlanePolyPatch>(pp)
         || isA<wedgePolyPatch>(pp)
        )
        {
            continue;
        }
        names.append(pp.name());
    }
    return names;
}


Foam::IOobject Foam::chainCloud::ledgerIO(IOobject::readOption r) const
{
    return IOobject
    (
        name() + "Ledger",
        mesh_.time().timeName(),
        "uniform"/cloud::prefix/name(),
        mesh_,
        r,
        IOobject::NO_WRITE,
        false
    );
}


Foam::IOobject Foam::chainCloud::memoryIO(IOobject::readOption r) const
{
    return IOobject
    (
        name() + "ContactMemory",
        mesh_.time().timeName(),
        "uniform"/cloud::prefix/name(),
        mesh_,
        r,
        IOobject::NO_WRITE,
        false
    );
}


Foam::labelList Foam::chainCloud::parcelIds() const
{
    labelList ids(size());
    label i = 0;
    for (const chainParcel& p : *this) ids[i++] = p.chainId();
    return ids;
}


namespace
{
    void splitKeys
    (
        const std::vector<std::pair<uint64_t, chainCore::Vec3>>& m,
        Foam::labelList& hi, Foam::labelList& lo, Foam::vectorField& v
    )
    {
        hi.setSize(m.size());
        lo.setSize(m.size());
        v.setSize(m.size());
        for (size_t k = 0; k < m.size(); ++k)
        {
            hi[k] = Foam::label(uint32_t(m[k].first >> 32));
            lo[k] = Foam::label(uint32_t(m[k].first & 0xffffffffu));
            v[k] = toVector(m[k].second);
        }
    }

    std::vector<std::pair<uint64_t, chainCore::Vec3>> joinKeys
    (
        const Foam::labelList& hi, const Foam::labelList& lo,
        const Foam::vectorField& v
    )
    {
        std::vector<std::pair<uint64_t, chainCore::Vec3>> m(hi.size());
        forAll(hi, k)
        {
            m[k].first = (uint64_t(uint32_t(hi[k])) << 32) | uint64_t(uint32_t(lo[k]));
            m[k].second = toVec3(v[k]);
        }
        return m;
    }
}


void Foam::chainCloud::writeContactMemory() const
{
    const ChainSystem::ContactMemory m = system_.contactMemory();
    dictionary d;
    d.add("chainIds", systemIds_);
    labelList nSeg(system_.chains().size());
    forAll(nSeg, k) nSeg[k] = system_.chains()[k].nSegments();
    d.add("nSegments", nSeg);
    if (halo_.valid() && halo_->lending())
    {
        // the chains to lend in the next step (a restart lends the same)
        d.add("lendNeighbours", halo_->neighbours());
        d.add("lend", halo_->lend());
    }
    if (halo_.valid())
    {
        // the neighbours' chains held here, whose contacts' memory the
        // next step hands over (sharedMemory: a restart hands over the same)
        d.add("ghostsFromNeighbours", halo_->neighbours());
        d.add("ghostsFrom", ghostsFrom_);
    }
    const std::pair<const char*, const std::vector<std::pair<uint64_t, Vec3>>*> parts[3] =
    {
        {"speculative", &m.speculative}, {"impact", &m.impact},
        {"history", &m.history}
    };
    for (const auto& part : parts)
    {
        labelList hi, lo;
        vectorField v;
        splitKeys(*part.second, hi, lo, v);
        dictionary s;
        s.add("keyHigh", hi);
        s.add("keyLow", lo);
        s.add("value", v);
        d.add(part.first, s);
    }
    localIOdictionary io(memoryIO(IOobject::NO_READ), d);
    io.regIOobject::writeObject
    (
        IOstream::ASCII,
        IOstream::currentVersion,
        mesh_.time().writeCompression(),
        true
    );
}


void Foam::chainCloud::readContactMemory()
{
    // (each processor's own: a localIOdictionary, where an IOdictionary
    // is global, read by the master and sent to all)
    IOobject io(memoryIO(IOobject::MUST_READ));
    if (!io.typeHeaderOk<localIOdictionary>(true)) return;
    localIOdictionary d(io);
    const labelList ids(d.get<labelList>("chainIds"));
    // written for the chain core's chains of that time (parallel: with the
    // ghosts); the chains found here take their memory along (the first
    // step maps it to the chains then, see buildSystem)
    labelList nSeg(ids.size(), -1);
    if (d.found("nSegments")) nSeg = d.get<labelList>("nSegments");
    if (halo_.valid() && halo_->lending() && d.found("lend"))
    {
        halo_->setLend(d.get<labelList>("lendNeighbours"), d.get<scalarList>("lend"));
    }
    Map<const chainParcel*> here(2*size());
    for (const chainParcel& p : *this) here.insert(p.chainId(), &p);
    ChainSystem::ContactMemory m;
    std::vector<std::pair<uint64_t, Vec3>>* parts[3] =
        {&m.speculative, &m.impact, &m.history};
    const char* names[3] = {"speculative", "impact", "history"};
    for (int k = 0; k < 3; ++k)
    {
        const dictionary& s = d.subDict(names[k]);
        *parts[k] = joinKeys
        (
            s.get<labelList>("keyHigh"), s.get<labelList>("keyLow"),
            s.get<vectorField>("value")
        );
    }
    std::vector<Chain> chains;
    forAll(ids, k)
    {
        const auto it = here.cfind(ids[k]);
        if (it.found())
        {
            chains.push_back(it.val()->makeChain(dim_));
        }
        else if (nSeg[k] > 0)
        {
            // a ghost then, or a chain now elsewhere: a placeholder of its
            // size keeps the numbering of the memory
            chains.push_back(Chain::uniform(dim_, nSeg[k], SegmentProperties()));
        }
        else
        {
            return;                     // an old file: start afresh
        }
    }
    system_.replaceChains(std::move(chains), std::vector<int>(ids.size(), -1));
    system_.setContactMemory(m);
    systemIds_ = ids;
    if (halo_.valid())
    {
        // the chains of each neighbour held here then, as written; from a
        // file without them, all that were not this processor's for every
        // neighbour (what a neighbour does not hold it leaves)
        ghostsFrom_.setSize(halo_->nNeighbours());
        if (d.found("ghostsFrom"))
        {
            const labelList procs(d.get<labelList>("ghostsFromNeighbours"));
            const List<labelList> from(d.get<List<labelList>>("ghostsFrom"));
            for (labelList& l : ghostsFrom_) l.clear();
            forAll(procs, i)
            {
                const label q = halo_->neighbours().find(procs[i]);
                if (q >= 0 && i < from.size()) ghostsFrom_[q] = from[i];
            }
        }
        else
        {
            DynamicList<label> others;
            for (const label id : ids)
            {
                if (!here.found(id)) others.append(id);
            }
            for (labelList& l : ghostsFrom_) l = others;
        }
    }
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::chainCloud::chainCloud
(
    const word& cloudName,
    const fvMesh& mesh,
    const vector& g,
    const carrierFields* carrier
)
:
    Cloud<chainParcel>(mesh, cloudName, false),
    mesh_(mesh),
    dict_
    (
        IOobject
        (
            cloudName + "Properties",
            mesh.time().constant(),
            mesh,
            IOobject::MUST_READ_IF_MODIFIED,
            IOobject::NO_WRITE
        )
    ),
    g_(g),
    dim_(mesh.nSolutionD() == 2 ? Dimension::two : Dimension::three),
    zMid_(0.5*(mesh.bounds().min().z() + mesh.bounds().max().z())),
    params_(),
    system_(SystemParameters()),
    flightRadius_(0), flightHeight_(0), flightZmin_(0), flightZmax_(0),
    tauForces_(GREAT),
    carrier_(carrier ? new carrierFields(*carrier) : nullptr),
    alphacMin_(0), maxClippedFraction_(0), smoothingLength_(0),
    clippedVolume_(0), segmentVolume_(0),
    nOwned_(0),
    nGhosts_(0),
    ledger_(wordList(), wordList(), wordList()),
    nextChainId_(0),
    nCentresAtWall_(0),
    nSubsteps_(0), nIterations_(0), nContacts_(0), maxSubSteps_(100000),
    maxSegmentCells_(3),
    maxOverlap_(0), maxJointError_(0), cpuTime_(0), coreTime_(0),
    contactSweeps_(0)
{
    if (mesh.nSolutionD() == 1)
    {
        FatalErrorInFunction
            << "Cloud " << cloudName << ": 1D meshes are not supported"
            << exit(FatalError);
    }
    if (twoD())
    {
        if (mesh.solutionD()[vector::Z] != -1)
        {
            FatalErrorInFunction
                << "Cloud " << cloudName << ": in a 2D mesh the chains move in "
                << "the xy-plane; the empty direction must be z (solutionD = "
                << mesh.solutionD() << ")" << exit(FatalError);
        }
        if (mag(g.z()) > SMALL*mag(g))
        {
            FatalErrorInFunction
                << "Cloud " << cloudName << ": gravity " << g
                << " must lie in the xy-plane of the 2D case" << exit(FatalError);
        }
    }

    readParameters();
    try
    {
        system_ = ChainSystem(params_);
    }
    catch (const InputError& e)
    {
        FatalIOErrorInFunction(dict_.subDict("chainDynamics"))
            << e.what() << exit(FatalIOError);
    }

    // non-wall patches the chains bounce off
    rebound_.setSize(mesh.boundaryMesh().size(), false);
    for (const word& name : dict_.getOrDefault<wordList>("reboundPatches", wordList()))
    {
        const label patchi = mesh.boundaryMesh().findPatchID(name);
        if (patchi < 0 || mesh.boundaryMesh()[patchi].coupled())
        {
            FatalIOErrorInFunction(dict_)
                << "Entry 'reboundPatches': '" << name << "' is not an "
                << "uncoupled patch" << nl << "    Valid patches: "
                << mesh.boundaryMesh().names() << exit(FatalIOError);
        }
        rebound_[patchi] = true;
    }
    readCoupling();

    if (Pstream::parRun())
    {
        halo_.reset(new chainHalo(mesh_));
        if (lendBy_ != "none") halo_->setLending(lendGain_);
    }
    buildWalls();
    buildPeriodic();
    buildFlights();
    updateWalls(mesh.time().value());

    // injectors and cloud functions
    wordList injectorNames;
    if (dict_.found("injectionModels"))
    {
        const dictionary& inj = dict_.subDict("injectionModels");
        for (const word& key : inj.toc())
        {
            injectors_.append(chainInjectionModel::New(inj.subDict(key), *this, key));
            injectorNames.append(key);
        }
    }
    if (dict_.found("forceModels"))
    {
        const dictionary& fm = dict_.subDict("forceModels");
        for (const word& key : fm.toc())
        {
            forces_.append(chainForceModel::New(fm.subDict(key), *this, key));
        }
    }
    if (lendBy_ != "none" && forces_.size())
    {
        // (the gas's loads are sampled in the owner's cells: a chain lent
        // and set aside has none there)
        FatalIOErrorInFunction(dict_)
            << "chainDynamics/lendChains " << lendBy_ << " needs a cloud "
            << "without forceModels (" << forces_.size() << " here): use "
            << "lendChains none" << exit(FatalIOError);
    }
    if (dict_.found("cloudFunctions"))
    {
        const dictionary& fns = dict_.subDict("cloudFunctions");
        for (const word& key : fns.toc())
        {
            functions_.append(chainCloudFunction::New(fns.subDict(key), *this, key));
        }
    }

    // chains at the start time, and the ledger carried over
    chainParcel::readFields(*this);
    ledger_ = chainLedger
    (
        injectorNames,
        exitPatchNames(),
        wordList({"lost"})
    );
    IOobject io(ledgerIO(IOobject::MUST_READ));
    if (io.typeHeaderOk<IOdictionary>(true))
    {
        IOdictionary d(io);
        ledger_.readDict(d);
        nextChainId_ = d.get<label>("nextChainId");
        nCentresAtWall_ = Pstream::master() ? d.getOrDefault<label>("nCentresAtWall", 0) : 0;
        if (d.found("injectors"))
        {
            for (chainInjectionModel& m : injectors_)
            {
                if (d.subDict("injectors").found(m.name()))
                {
                    m.readState(d.subDict("injectors").subDict(m.name()));
                }
            }
        }
    }
    else
    {
        // chains given in the start time without a ledger are the initial ones
        const chainLedger::entry e = inDomain();
        scalar m = 0;
        for (const chainParcel& p : *this) m += p.mass();
        ledger_.setInitial(size(), m);
        label maxId = -1;
        for (const chainParcel& p : *this) maxId = max(maxId, p.chainId());
        nextChainId_ = returnReduce(maxId, maxOp<label>()) + 1;
        if (e.n)
        {
            Info<< "    " << e.n << " chains read at the start time" << endl;
        }
        if (e.n && mesh_.time().value() > 0)
        {
            // a restart whose uniform/ directory did not come along (a
            // processor directory copied without the time it links to):
            // the chains are taken as given, but the injectors have lost
            // their state and start again (a fill fills once more)
            WarningInFunction
                << e.n << " chains read at time " << mesh_.time().timeName()
                << " without the ledger " << io.objectPath() << nl
                << "    They count as the initial chains, and the injectors "
                << "start afresh: " << injectorNames << nl
                << "    If this is a restart, the time's uniform/ directory is "
                << "missing (decomposePar links processor*/<time>/uniform to "
                << "../../<time>/uniform)" << endl;
        }
    }

    readContactMemory();
    if (coupled()) depositVolume();

    Info<< "Chain cloud " << cloudName << ": " << (twoD() ? "2D" : "3D")
        << ", " << returnReduce(size(), sumOp<label>()) << " chains, "
        << system_.walls().size() << " wall faces and flights, "
        << injectors_.size() << " injectors, " << functions_.size()
        << " cloud functions" << endl;
}


Foam::chainCloud::~chainCloud()
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::chainLedger::entry Foam::chainCloud::localInDomain() const
{
    chainLedger::entry e;
    e.n = size();
    for (const chainParcel& p : *this) e.m += p.mass();
    return e;
}


Foam::chainLedger::entry Foam::chainCloud::inDomain() const
{
    chainLedger::entry e = localInDomain();
    reduce(e.n, sumOp<label>());
    reduce(e.m, sumOp<scalar>());
    return e;
}


Foam::fileName Foam::chainCloud::outputDir(const word& fnName) const
{
    fileName d = mesh_.time().globalPath()/"postProcessing"/cloud::prefix/name()
        /fnName/mesh_.time().timeName(mesh_.time().startTime().value());
    return d;
}


bool Foam::chainCloud::addChain
(
    const Chain& c,
    const label typeId,
    const word& injector
)
{
    const point x = toVector(c.massCentre());
    const label celli = mesh_.findCell(x);
    // the lowest processor rank that holds the point takes it
    const label owner = returnReduce
    (
        celli >= 0 ? Pstream::myProcNo() : Pstream::nProcs(),
        minOp<label>()
    );
    if (owner == Pstream::nProcs()) return false;

    if (coupled() && owner == Pstream::myProcNo())
    {
        // the documented cell-size limit of the coupling: the drag samples
        // the gas at two Gauss points per segment (cell values), so a
        // segment may span at most maxSegmentCells cells
        const scalar dx = cellSize(celli);
        for (int i = 0; i < c.nSegments(); ++i)
        {
            const scalar L = c.segment(i).length;
            if (L > maxSegmentCells_*dx*(1 + 1e-9))
            {
                FatalIOErrorInFunction(dict_)
                    << "Injection model " << injector << ": a segment "
                    << L << " m long in cell " << celli << " at " << x
                    << " of size " << dx << " m spans " << L/dx
                    << " cells, more than coupling/maxSegmentCells "
                    << maxSegmentCells_ << " (the drag samples the gas at "
                    << "two points per segment)" << nl << "    Use shorter "
                    << "segments (more per chain) or a coarser mesh"
                    << exit(FatalIOError);
            }
        }
    }

    const label id = nextChainId_++;
    if (owner == Pstream::myProcNo())
    {
        chainParcel* p = new chainParcel(mesh_, x, celli);
        p->storeChain(c);
        p->chainId() = id;
        p->typeId() = typeId;
        p->birthTime() = mesh_.time().value();
        addParticle(p);
        ledger_.injected(injector, p->mass());
    }
    return true;
}


void Foam::chainCloud::exitThroughPatch(const chainParcel& p, const label patchi)
{
    ledger_.left(mesh_.boundaryMesh()[patchi].name(), p.mass());
    exits_.append(scalar(p.chainId()));
    exits_.append(scalar(patchi));
    exits_.append(mesh_.time().value() - p.birthTime());
    exits_.append(p.mass());
}


void Foam::chainCloud::writeExits()
{
    // collective: the exits of this step, gathered on the master
    List<scalarList> all(Pstream::nProcs());
    all[Pstream::myProcNo()] = exits_;
    exits_.clear();
    Pstream::gatherList(all);
    if (!Pstream::master()) return;
    label n = 0;
    for (const scalarList& l : all) n += l.size();
    if (!n && exitsFile_.valid()) return;
    if (!exitsFile_.valid())
    {
        mkDir(outputDir("exits"));
        exitsFile_.reset(new OFstream(outputDir("exits")/"exits.dat"));
        exitsFile_()
            << "# chains leaving the domain: time, chain id, patch, residence"
            << " time (time since the chain entered) [s], mass [kg]" << nl
            << "# time chainId patch residenceTime mass" << nl;
    }
    OFstream& os = exitsFile_();
    const scalar t = mesh_.time().value();
    for (const scalarList& l : all)
    {
        for (label i = 0; i + 3 < l.size(); i += 4)
        {
            os  << t << ' ' << label(l[i]) << ' '
                << mesh_.boundaryMesh()[label(l[i + 1])].name() << ' '
                << l[i + 2] << ' ' << l[i + 3] << nl;
        }
    }
    os.flush();
}


void Foam::chainCloud::keepFreedMemory()
{
    #ifdef __GLIBC__
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    #endif
}


Foam::List<Foam::scalarList> Foam::chainCloud::sharedMemory
(
    const labelList& ids
) const
{
    // each neighbour's chains here (its ghosts, the chains sent to it or
    // lent to it, and its chains held here in the last step, lent here or
    // not: it holds them still), by id, and the chain core's memory
    // entries (in the numbering of the last step: systemIds_) that name
    // one of them (memoryEntrySize numbers each)
    const std::vector<Chain>& old = system_.chains();
    const label nq = halo_->nNeighbours();
    Map<label> oldIndex(2*systemIds_.size());
    forAll(systemIds_, c) oldIndex.insert(systemIds_[c], c);
    // marked[q][c]: old chain c is one of q's chains here
    List<List<char>> marked(nq, List<char>(label(old.size()), char(0)));
    for (label q = 0; q < nq; ++q)
    {
        auto mark = [&](const label id)
        {
            const auto it = oldIndex.cfind(id);
            if (it.found() && it.val() < marked[q].size()) marked[q][it.val()] = 1;
        };
        for (const label k : halo_->sent()[q]) mark(ids[k]);
        for (const label k : halo_->pairedIn()[q]) mark(ids[k]);
        for (const label k : halo_->lentOut()[q]) mark(ownedIds_[k]);
        if (q < ghostsFrom_.size())
        {
            for (const label id : ghostsFrom_[q]) mark(id);
        }
    }
    const std::vector<uint64_t> first = firstSegments(old);
    const uint64_t nSeg = first.back();
    // (each segment's chain from a table, not a search of the first
    // segments for each end of each entry)
    const std::vector<label> chainOfSegment = chainOfSegments(first);
    auto chainOf = [&](const uint64_t s) { return chainOfSegment[size_t(s)]; };
    List<DynamicList<scalar>> out(nq);
    // (the chain core's memory visited in place: a copy of it all each
    // step, for the few entries near the boundaries, was most of this)
    system_.forEachContactMemory
    (
        [&](const int kind, const std::pair<uint64_t, Vec3>& e)
        {
            uint64_t a, b;
            int feature, shift;
            if (!system_.decodeContactKey(e.first, nSeg, a, b, feature, shift) || shift != 0) return;
            const label ca = chainOf(a);
            const label cb = (b < nSeg) ? chainOf(b) : -1;
            const scalar entry[memoryEntrySize] =
            {
                scalar(kind), scalar(systemIds_[ca]), scalar(a - first[ca]),
                (cb >= 0) ? scalar(systemIds_[cb]) : scalar(-1 - label(b - nSeg)),
                (cb >= 0) ? scalar(b - first[cb]) : scalar(0),
                scalar(feature), e.second.x(), e.second.y(), e.second.z()
            };
            for (label q = 0; q < nq; ++q)
            {
                if (!marked[q][ca] && !(cb >= 0 && marked[q][cb])) continue;
                for (const scalar x : entry) out[q].append(x);
            }
        }
    );
    List<scalarList> result(nq);
    forAll(out, q) result[q].transfer(out[q]);
    return result;
}


void Foam::chainCloud::mergeSharedMemory(const List<scalarList>& out)
{
    // sends sharedMemory's entries, takes the neighbours' into the new
    // numbering (a pair whose order here is the other's reversed: the
    // normal flips, so the first tangent does and the second does not,
    // which takes the value's third component's sign; the ends of a
    // parallel pair, features 1 and 2, go by the other segment's axis,
    // swapped if it points the other way)
    const labelList& procs = halo_->neighbours();
    PstreamBuffers bufs(Pstream::commsTypes::nonBlocking);
    forAll(procs, q)
    {
        UOPstream os(procs[q], bufs);
        os << out[q];
    }
    bufs.finishedSends();
    const std::vector<Chain>& chains = system_.chains();
    Map<label> at(2*systemIds_.size());
    forAll(systemIds_, k) at.insert(systemIds_[k], k);
    const std::vector<uint64_t> first = firstSegments(chains);
    const uint64_t nSeg = first.back();
    ChainSystem::ContactMemory m;
    std::vector<std::pair<uint64_t, Vec3>>* parts[3] =
        {&m.speculative, &m.impact, &m.history};
    forAll(procs, q)
    {
        UIPstream is(procs[q], bufs);
        scalarList in;
        is >> in;
        for (label i = 0; i + memoryEntrySize <= in.size(); i += memoryEntrySize)
        {
            const int kind = int(in[i]);
            const auto ia = at.cfind(label(in[i + 1]));
            if (kind < 0 || kind > 2 || !ia.found()) continue;
            const label ca = ia.val();
            const int sa = int(in[i + 2]);
            const label idB = label(in[i + 3]);
            const int sb = int(in[i + 4]);
            int feature = int(in[i + 5]);
            Vec3 v(in[i + 6], in[i + 7], in[i + 8]);
            if (sa >= chains[ca].nSegments()) continue;
            uint64_t a = first[ca] + uint64_t(sa), b;
            if (idB < 0)
            {
                b = nSeg + uint64_t(-1 - idB);
            }
            else
            {
                const auto ib = at.cfind(idB);
                if (!ib.found() || sb >= chains[ib.val()].nSegments()) continue;
                const label cb = ib.val();
                b = first[cb] + uint64_t(sb);
                if (b < a)
                {
                    std::swap(a, b);
                    v.z() = -v.z();
                    if (feature == 1 || feature == 2)
                    {
                        const Vec3 ta = chains[ca].segmentEnd(sa) - chains[ca].segmentStart(sa);
                        const Vec3 tb = chains[cb].segmentEnd(sb) - chains[cb].segmentStart(sb);
                        if (ta.dot(tb) < 0) feature = 3 - feature;
                    }
                }
                else if (b == a) continue;
            }
            parts[kind]->push_back({ChainSystem::contactKey(a, b, feature, 0), v});
        }
    }
    memoryTaken_ = label(system_.mergeContactMemory(m));
    // (a pass over the whole memory every step: with the debug switch,
    // DebugSwitches { chainCloud 1; }, for restart checks)
    if (debug) memoryChecksum();
}


void Foam::chainCloud::memoryChecksum()
{
    // each entry's kind, chains (by id), segments, feature, periodic shift
    // and impulse bits mixed into 64 bits (splitmix64), summed in two
    // 20-bit parts: exact in double precision, independent of the order
    // and of the processors' numbering; a restart that hands over other
    // entries, or other impulses, gives other sums (but for one change in
    // 2^40)
    const std::vector<uint64_t> first = firstSegments(system_.chains());
    const uint64_t nSeg = first.back();
    const std::vector<label> chainOfSegment = chainOfSegments(first);
    auto chainOf = [&](const uint64_t seg) { return chainOfSegment[size_t(seg)]; };
    auto mix = [](uint64_t h, const uint64_t x)
    {
        h += x + 0x9E3779B97F4A7C15ULL;
        h = (h ^ (h >> 30))*0xBF58476D1CE4E5B9ULL;
        h = (h ^ (h >> 27))*0x94D049BB133111EBULL;
        return h ^ (h >> 31);
    };
    memoryEntries_ = 0;
    memoryHash_ = scalar(0);
    system_.forEachContactMemory
    (
        [&](const int kind, const std::pair<uint64_t, Vec3>& e)
        {
            uint64_t h = mix(0, uint64_t(kind));
            uint64_t a, b;
            int feature, shift;
            if (system_.decodeContactKey(e.first, nSeg, a, b, feature, shift))
            {
                const label ca = chainOf(a);
                h = mix(h, uint64_t(systemIds_[ca]));
                h = mix(h, a - first[ca]);
                if (b < nSeg)
                {
                    const label cb = chainOf(b);
                    h = mix(h, uint64_t(systemIds_[cb]));
                    h = mix(h, b - first[cb]);
                }
                else
                {
                    h = mix(h, ~(b - nSeg));        // a wall
                }
                h = mix(h, uint64_t(feature));
                h = mix(h, uint64_t(int64_t(shift)));
            }
            else
            {
                h = mix(h, e.first);
            }
            for (int d = 0; d < 3; ++d)
            {
                uint64_t bits;
                const double x = e.second(d);
                std::memcpy(&bits, &x, sizeof bits);
                h = mix(h, bits);
            }
            memoryEntries_ += 1;
            memoryHash_[0] += scalar(h & 0xFFFFF);
            memoryHash_[1] += scalar((h >> 20) & 0xFFFFF);
        }
    );
}


void Foam::chainCloud::buildSystem
(
    const DynamicList<chainParcel*>& parcels,
    const scalar dt
)
{
    // the chain core's chains: the parcels' in order, then (in parallel)
    // the ghosts of the neighbours' chains near the processor boundaries
    // (the last step's stored chains are about to go: advancedChain)
    storedAt_.clear();
    DynamicList<label> ids(parcels.size());
    for (const chainParcel* p : parcels) ids.append(p->chainId());
    nOwned_ = parcels.size();
    ownedIds_ = ids;
    nCoreOwned_ = nOwned_;
    coreOf_ = identity(nOwned_);
    nGhosts_ = 0;
    // serially, the same chains as the core holds (no chain came or
    // left): each made anew from its parcel in the core's own storage,
    // the contact memory kept (a copy of every chain made apart, with a
    // score of allocations each, was a tenth of a coupled step)
    if
    (
        !halo_.valid()
     && ids.size() == systemIds_.size() && UList<label>(ids) == systemIds_
     && label(system_.chains().size()) == ids.size()
    )
    {
        forAll(parcels, k)
        {
            system_.setChainWith
            (
                int(k), [&](Chain& c) { parcels[k]->makeChain(dim_, c); }
            );
        }
        return;
    }
    std::vector<Chain> chains;
    chains.reserve(parcels.size());
    for (const chainParcel* p : parcels) chains.push_back(p->makeChain(dim_));
    if (halo_.valid())
    {
        // reach (chainHalo): the largest extent of a chain from its mass
        // centre, two radii, and the distance this chain and the fastest
        // that could meet it can travel in the step
        scalar e = 0, d = 0;
        scalarList v(chains.size(), 0);
        forAll(v, k)
        {
            const Chain& c = chains[k];
            e = max(e, c.extent());
            for (int i = 0; i < c.nSegments(); ++i) d = max(d, c.segment(i).diameter);
            v[k] = c.maxPointSpeed();
            if (!std::isfinite(v[k])) v[k] = 0;     // the step's guard names it
        }
        reduce(e, maxOp<scalar>());
        reduce(d, maxOp<scalar>());
        if (haloChains_)
        {
            // the chain core's pair gap within a sub-step is (v_a + v_b) h
            // + |g| h^2 + d_min/10 (h <= dt): a fifth of the largest
            // diameter more
            halo_->setChainReach
            (
                params_.gravity.norm()*dt*dt + 0.2*d,
                system_.periodicShifts()
            );
        }
        std::vector<Chain> ghosts;
        DynamicList<label> ghostIds;
        halo_->exchange(chains, ids, v, e + d, dt, nOwned_, ghosts, ghostIds);
        nGhosts_ = ghosts.size();
        // the owned chains the core holds (all but those lent beyond
        // reach of the chains advanced here)
        const labelList& kept = halo_->keptOwned();
        coreOf_.setSize(nOwned_);
        forAll(halo_->asideOwned(), j) coreOf_[halo_->asideOwned()[j]] = -1 - j;
        forAll(kept, i) coreOf_[kept[i]] = i;
        if (kept.size() != nOwned_)
        {
            std::vector<Chain> core;
            core.reserve(kept.size() + ghosts.size());
            DynamicList<label> coreIds(kept.size() + ghostIds.size());
            for (const label k : kept)
            {
                core.push_back(std::move(chains[k]));
                coreIds.append(ids[k]);
            }
            chains.swap(core);
            ids.transfer(coreIds);
        }
        nCoreOwned_ = kept.size();
        for (Chain& g : ghosts) chains.push_back(std::move(g));
        ids.append(ghostIds);
    }
    // the memory of the contacts of chains now held by a neighbour too,
    // which it may resolve from now on (a chain lent to it, a ghost it did
    // not hold, with parallelContacts once a contact of a chain whose
    // advancer changed): sent before the chain core takes the new chains,
    // merged after
    List<scalarList> memoryOut;
    if (halo_.valid())
    {
        memoryOut = sharedMemory(ids);
        memorySent_ = 0;
        for (const scalarList& o : memoryOut) memorySent_ += o.size()/memoryEntrySize;
        memoryHeld_ = 0;
        for (const labelList& l : ghostsFrom_) memoryHeld_ += l.size();
        // (the next step's: the chains of each neighbour held here)
        ghostsFrom_.setSize(halo_->nNeighbours());
        forAll(ghostsFrom_, q)
        {
            ghostsFrom_[q] = SubList<label>(ids, halo_->ghostCount(q), halo_->ghostStart(q));
        }
    }
    if
    (
        ids.size() == systemIds_.size() && UList<label>(ids) == systemIds_
     && label(system_.chains().size()) == ids.size()
    )
    {
        // the same chains: the contact memory stays as it is
        forAll(ids, k) system_.setChain(k, chains[k]);
    }
    else
    {
        // chains came, left or changed processor: the memory of the pairs
        // that stay is carried over
        Map<label> old(2*systemIds_.size());
        forAll(systemIds_, k) old.insert(systemIds_[k], k);
        std::vector<int> from(chains.size(), -1);
        forAll(ids, k)
        {
            const auto it = old.cfind(ids[k]);
            if (it.found()) from[k] = int(it.val());
        }
        system_.replaceChains(std::move(chains), from);
        systemIds_.transfer(ids);
    }
    if (halo_.valid() && contactsOnce_)
    {
        // each contact resolved once: the chain core's rule needs the
        // chains' ids, which it owns, and which others hold as well
        // (with lending, the chains this processor advances)
        const label n = systemIds_.size();
        std::vector<long> key(n);
        for (label k = 0; k < n; ++k) key[k] = long(systemIds_[k]);
        std::vector<char> owned, shared;
        halo_->roles(n, nCoreOwned_, owned, shared);
        system_.setExchange(halo_.operator->(), key, owned, shared);
    }
    if (halo_.valid()) mergeSharedMemory(memoryOut);
}


void Foam::chainCloud::stepTooLarge
(
    scalar h,
    scalar left,
    const labelList& ids
)
{
    // name the time, the criterion that sets the sub-step, its chain and
    // the quantity: the step cannot be taken in at most maxSubSteps
    const ChainSystem::StepLimit l = system_.stableTimeStepLimit();
    int worst;
    bool finite;
    const scalar vMax = system_.fastestChain(worst, finite);
    const bool loads = forces_.size() && 0.5*tauForces_ < l.h;
    const int chain = finite ? (l.chain >= 0 ? l.chain : worst) : worst;
    label id = -1;
    if (chain >= 0 && chain < ids.size()) id = ids[chain];
    const Time& rt = mesh_.time();
    FatalErrorInFunction
        << "Time " << rt.timeName() << ": the time step " << rt.deltaTValue()
        << " s is too large for the chains: the chain sub-step collapsed to "
        << h << " s (" << left << " s of the step left, at most "
        << maxSubSteps_ << " sub-steps: maxSubSteps)." << nl
        << "    Limited by: ";
    if (!finite)
    {
        FatalError<< "a non-finite state (NaN or Inf): Chain " << id
            << " (local " << chain << ")";
    }
    else if (loads)
    {
        FatalError<< "the loads' relaxation time m|u|/|F| (half of it, "
            << 0.5*tauForces_ << " s); the fastest is Chain " << id
            << " at " << vMax << " m/s";
    }
    else
    {
        FatalError<< "the " << l.name() << " = " << l.h << " s: Chain " << id;
        if (l.kind == ChainSystem::StepLimit::Kind::motion)
        {
            FatalError<< " moving at " << vMax << " m/s";
        }
        else if (l.kind == ChainSystem::StepLimit::Kind::jointSpring && chain >= 0)
        {
            FatalError<< " (rate " << system_.chains()[chain].springRate() << " 1/s)";
        }
    }
    FatalError<< nl << "    Reduce deltaT or maxDeltaT, raise maxSubSteps, or "
        << "check the forces, the joint and contact stiffness in "
        << dict_.name() << exit(FatalError);
}


void Foam::chainCloud::evolve()
{
    const Time& rt = mesh_.time();
    const scalar dt = rt.deltaTValue();
    const scalar t1 = rt.value();
    const scalar t0 = t1 - dt;
    clockTime clock;

    for (chainInjectionModel& m : injectors_) m.inject(t0, t1);
    for (chainCloudFunction& f : functions_) f.preEvolve();

    // the chain core advances every chain over the step
    updateWalls(t0);
    const bool meshMoves = mesh_.moving();
    if (meshMoves)
    {
        moveWalls(dt);
        if (halo_.valid()) halo_->build();
    }
    DynamicList<chainParcel*> parcels(size());
    for (chainParcel& p : *this) parcels.append(&p);
    const scalar tb0 = clock.elapsedTime();
    buildSystem(parcels, dt);
    buildTime_ = clock.elapsedTime() - tb0;
    syncTime_ = 0;
    system_.resetContactWork();
    // external loads (the gas): sampled now, following the segments over
    // the sub-steps, each sub-step at most half the loads' relaxation time
    if (coupled())
    {
        UTrans_ = Zero;
        UCoeff_ = Zero;
    }
    chainCells_.setSize(parcels.size());
    forAll(parcels, k) chainCells_[k] = parcels[k]->cell();
    if (forces_.size())
    {
        for (chainForceModel& m : forces_) m.prepare(system_.chains());
        applyForces();
    }
    // the loads are those of the chains' state (the first sub-step's)
    bool loadsCurrent = true;
    system_.setTime(t0);
    const long steps0 = system_.statistics().totalSteps;
    nIterations_ = 0;
    contactSweeps_ = 0;
    solves_ = chainCore::StepStatistics();
    coreTime_ = 0;
    contactSteps_ = 0;
    if (halo_.valid()) halo_->resetExchangeTime();
    nContacts_ = 0;
    maxOverlap_ = 0;
    const bool parallel = Pstream::parRun();
    if (parcels.size() || parallel)
    {
        // advance, gathering statistics per sub-step; in parallel every
        // processor takes the same sub-steps (the smallest stable one) and
        // the ghosts start each from their owners' state
        // the sub-steps from what is left of the step, never from the
        // clock (t0 + dt - t is rounded by the value of t: a run restarted
        // from a written time would take other sub-steps)
        const scalar tEnd = t0 + dt;
        scalar left = dt;
        while (left > 1e-12*dt)
        {
            // the chains set anew (buildSystem, the halo) take their mass
            // matrices and accelerations here: the chain core's work,
            // timed as its own (it was the coupling's until session 38:
            // 5.7 ms of the Goldschmidt mesh's 33 ms a step)
            const scalar tu0 = clock.elapsedTime();
            system_.update();
            const scalar ts0 = clock.elapsedTime();
            coreTime_ += ts0 - tu0;
            if (halo_.valid())
            {
                // the ghosts as their owners are now (not as this processor
                // moved them), before the step is chosen from their speeds
                // (the chains updated above)
                halo_->refresh(system_);
            }
            const scalar hStable = system_.stableTimeStep();
            scalar h = min(hStable, left);
            if (forces_.size()) h = min(h, 0.5*tauForces_);
            if (parallel) reduce(h, minOp<scalar>());
            if (left - h < 0.01*h) h = left;
            // the step must be taken in at most maxSubSteps: a step too
            // large for the stiffness (or a non-finite chain) stops here
            if
            (
                !(h > 1e-9*dt)
             || !(scalar(system_.statistics().totalSteps - steps0) + left/h <= maxSubSteps_)
            )
            {
                stepTooLarge(h, left, systemIds_);
            }
            if (forces_.size())
            {
                if (!loadsCurrent) applyForces();
                transferMomentum(h);
                if (halo_.valid()) halo_->refresh(system_, chainHalo::part::loads);
            }
            loadsCurrent = false;
            if (parallel)
            {
                // contacts detected as in serial: at the speed of the
                // fastest chain of all processors
                int worst;
                bool finite;
                scalar v = system_.fastestChain(worst, finite);
                if (!finite) v = 0;
                system_.setDetectionSpeed(returnReduce(v, maxOp<scalar>()));
            }
            const scalar tc0 = clock.elapsedTime();
            syncTime_ += tc0 - ts0;
            system_.step(h);
            left -= h;
            coreTime_ += clock.elapsedTime() - tc0;
            const StepStatistics& s = system_.statistics();
            nIterations_ += s.iterations;
            solves_.addSolves(s);
            contactSweeps_ += scalar(s.contactSweeps);
            contactSteps_ += scalar(s.nContacts);
            nContacts_ = max(nContacts_, label(s.nContacts));
            maxOverlap_ = max(maxOverlap_, s.maxOverlap);
        }
        system_.setTime(tEnd);
        if (halo_.valid() && halo_->lending())
        {
            // the chains lent out as their borrowers left them; then the
            // next step's lending from this step's work
            system_.update();
            halo_->refresh(system_);
            // (work: in contact updates, a contact found and built costs
            // about 50 a sub-step, a chain advanced 140: the drum's core
            // times on 2 ranks with haloReach chains fitted over 400
            // processor-steps, an update at 20 ns (its share of the
            // profile), a contact 1,030 ns and a chain 2,760 ns, within
            // 4 %; the earlier 36 and 160, fitted before haloReach chains,
            // left the processor with the denser bed 3 % slower in its core
            // time, step after step)
            const scalar chainSteps =
                scalar(system_.chains().size())
               *scalar(system_.statistics().totalSteps - steps0);
            // (coreTime with parallelContacts once: less the time in the
            // speed exchanges, where a processor waits for the others)
            const scalar work = (lendBy_ == "coreTime")
                ? coreTime_ - (contactsOnce_ ? halo_->exchangeTime() : 0)
                : contactSweeps_ + 50*contactSteps_ + 140*chainSteps;
            halo_->balance(work, scalar(system_.chains().size()));
        }
    }
    nSubsteps_ = system_.statistics().totalSteps - steps0;
    maxJointError_ = system_.maxJointError();

    // (buildSystem emptied storedAt_)
    storedAt_.resize(2*parcels.size() + 1);
    forAll(parcels, k)
    {
        const label i = coreOf_[k];
        const Chain& c = (i >= 0) ? system_.chains()[i] : halo_->aside()[size_t(-1 - i)];
        parcels[k]->storeChain(c);
        storedAt_.set(parcels[k]->chainId(), k);
        parcels[k]->displacement() = toVector(c.massCentre()) - parcels[k]->position();
        if (twoD()) parcels[k]->displacement().z() = 0;
    }

    if (meshMoves)
    {
        // the mesh moved under the parcels: place each at its chain's mass
        // centre; one whose centre is in no cell left the mesh (counted)
        DynamicList<chainParcel*> gone;
        for (chainParcel* p : parcels)
        {
            const point x = p->position() + p->displacement();
            const label celli = mesh_.findCell(x);
            if (celli < 0)
            {
                gone.append(p);
                continue;
            }
            p->relocate(x, celli);
        }
        for (chainParcel* p : gone)
        {
            ledger_.removed("lost", p->mass());
            deleteParticle(*p);
        }
    }
    else
    {
        // the mass centres follow through the mesh
        chainParcel::trackingData td(*this);
        Cloud<chainParcel>::move(*this, td, dt);
    }

    if (coupled()) depositVolume();

    // ledger: every chain accounted for
    const chainLedger::entry e = inDomain();
    const scalar dm = ledger_.check(e, name());
    ledger_.writeRow(outputDir("ledger"), t1, e);
    writeExits();
    if (mag(dm) > 1e-9*max(e.m, SMALL))
    {
        WarningInFunction
            << "Chain ledger mass imbalance " << dm << " kg" << endl;
    }

    for (chainCloudFunction& f : functions_) f.postEvolve();
    if (rt.writeTime())
    {
        for (chainCloudFunction& f : functions_) f.write();
    }

    cpuTime_ = clock.elapsedTime();
    info();
}


template<class Type, class Value>
Foam::Map<Foam::List<Type>> Foam::chainCloud::bySegment
(
    const std::vector<std::vector<Value>>& perSegment
) const
{
    Map<List<Type>> t(2*nOwned_ + 1);
    for (label k = 0; k < nCoreOwned_ && k < label(perSegment.size()); ++k)
    {
        List<Type> c(label(perSegment[k].size()));
        forAll(c, i) c[i] = Type(perSegment[k][i]);
        t.insert(systemIds_[k], c);
    }
    if (halo_.valid() && halo_->lending())
    {
        // the chains lent out: their borrowers' numbers (those of a lent
        // chain kept here are a ghost's, of the contacts seen from here)
        const List<List<scalarList>> back
        (
            halo_->returnLent
            (
                [&](const label k, DynamicList<scalar>& data)
                {
                    for (const Value& x : perSegment[size_t(k)]) data.append(scalar(x));
                }
            )
        );
        forAll(back, q)
        {
            forAll(back[q], j)
            {
                const scalarList& v = back[q][j];
                List<Type> c(v.size());
                forAll(c, i) c[i] = Type(v[i]);
                t.set(ownedIds_[halo_->lentOut()[q][j]], c);
            }
        }
    }
    return t;
}


const chainCore::Chain* Foam::chainCloud::advancedChain(const label chainId) const
{
    const auto it = storedAt_.cfind(chainId);
    if (!it.found()) return nullptr;
    const label i = coreOf_[it.val()];
    return (i >= 0) ? &system_.chains()[i] : &halo_->aside()[size_t(-1 - i)];
}


const chainCore::Chain& Foam::chainCloud::chainOf
(
    const chainParcel& p,
    std::unique_ptr<chainCore::Chain>& made
) const
{
    if (const Chain* c = advancedChain(p.chainId())) return *c;
    made.reset(new Chain(p.makeChain(dim_)));
    return *made;
}


Foam::Map<Foam::labelList>
Foam::chainCloud::segmentContacts() const
{
    return bySegment<label>(system_.contactCounts());
}


Foam::Map<Foam::scalarList>
Foam::chainCloud::segmentWork() const
{
    return bySegment<scalar>(system_.contactWork());
}


void Foam::chainCloud::info() const
{
    // (every reduction of the report in one: reductions)
    chainLedger::entry e = localInDomain();
    scalar KE = 0;
    for (label k = 0; k < nCoreOwned_; ++k) KE += system_.chains()[k].kineticEnergy();
    if (halo_.valid())
    {
        for (const Chain& c : halo_->aside()) KE += c.kineticEnergy();
    }
    const bool halo = halo_.valid();
    reductions r;
    const label iN = r.sum(e.n), iM = r.sum(e.m), iKE = r.sum(KE);
    const label iSub = r.max(nSubsteps_), iIt = r.max(nIterations_);
    const label iCon = r.sum(nContacts_);
    const label iSolves = r.sum(solves_.solves), iCapped = r.sum(solves_.cappedSolves);
    const label iLast = r.max(solves_.maxLastChange);
    const label iRec = r.sum(solves_.recoverySolves);
    const label iRecCapped = r.sum(solves_.cappedRecoverySolves);
    const label iRecLast = r.max(solves_.maxRecoveryChange);
    const label iOver = r.max(maxOverlap_), iJoint = r.max(maxJointError_);
    const label iWall = r.sum(nCentresAtWall_);
    reductions::range iOwned, iGhost, iCore, iSweep, iExTime;
    label iBuild = 0, iSync = 0, iSent = 0, iTaken = 0, iHeld = 0;
    label iLentOut = 0, iLentIn = 0, iEx = 0;
    if (halo)
    {
        iOwned = r.minMax(nOwned_);
        iGhost = r.minMax(nGhosts_);
        iCore = r.minMax(coreTime_);
        iSweep = r.minMax(contactSweeps_);
        iBuild = r.max(buildTime_);
        iSync = r.max(syncTime_);
        iSent = r.sum(memorySent_);
        iTaken = r.sum(memoryTaken_);
        iHeld = r.sum(memoryHeld_);
        if (halo_->lending())
        {
            iLentOut = r.max(halo_->nLentOut());
            iLentIn = r.max(halo_->nLentIn());
        }
        if (contactsOnce_)
        {
            iEx = r.max(halo_->nExchanges());
            iExTime = r.minMax(halo_->exchangeTime());
        }
    }
    r.reduce();
    e.n = r.label(iN);
    e.m = r[iM];
    Info<< "Cloud: " << name() << nl
        << "    Chains in system                = " << e.n << nl
        << "    Mass in system                  = " << e.m << nl
        << "    Kinetic energy                  = " << r[iKE] << nl
        << "    Sub-steps, solver sweeps        = "
        << r.label(iSub) << ", " << r.label(iIt) << nl;
    if (params_.contactModel == "impulse")
    {
        // (each solve sweeps each island of chains in contact until its
        // last sweep changed no relative velocity by tolerance, or
        // maxIterations times: the velocities' solves, then the split
        // impulse's; in parallel summed over the processors)
        Info<< "    Solves at maxIterations         = "
            << r.label(iCapped) << " of " << r.label(iSolves)
            << " (largest last change " << r[iLast] << " m/s), overlaps "
            << r.label(iRecCapped) << " of " << r.label(iRec)
            << " (" << r[iRecLast] << " m/s); tolerance "
            << params_.tolerance << " m/s" << nl;
    }
    Info<< "    Contacts (max per sub-step)     = " << r.label(iCon) << nl
        << "    Max overlap / joint gap         = "
        << r[iOver] << " m, " << r[iJoint] << " L" << nl
        << "    Centres stopped at walls (total) = " << r.label(iWall) << nl;
    if (halo)
    {
        // load balance: chains owned and ghost copies held per processor
        Info<< "    Chains owned per processor      = "
            << r.label(iOwned.min) << " - " << r.label(iOwned.max) << nl
            << "    Ghost chains per processor      = "
            << r.label(iGhost.min) << " - " << r.label(iGhost.max) << nl
            << "    Chain core time per processor   = "
            << r[iCore.min] << " - " << r[iCore.max] << " s of "
            << cpuTime_ << " s" << nl
            << "    Contact sweeps per processor    = "
            << r[iSweep.min] << " - " << r[iSweep.max] << nl
            << "    Build, between sub-steps [s]    = "
            << r[iBuild] << ", " << r[iSync] << nl
            << "    Contact memory sent, taken      = "
            << r.label(iSent) << ", " << r.label(iTaken)
            << " (of the neighbours' chains held before: "
            << r.label(iHeld) << ")" << nl;
        if (debug)
        {
            Info<< "    Contact memory entries, hashes  = "
                << label(returnReduce(memoryEntries_, sumOp<scalar>())) << ", "
                << label(std::fmod(returnReduce(memoryHash_[0], sumOp<scalar>()), 1048576.0)) << " "
                << label(std::fmod(returnReduce(memoryHash_[1], sumOp<scalar>()), 1048576.0)) << nl;
        }
        if (Pstream::nProcs() <= 8)
        {
            // which processor carries the load (a few processors: each)
            scalarList w(Pstream::nProcs(), scalar(0));
            w[Pstream::myProcNo()] = contactSweeps_;
            Pstream::gatherList(w);
            Info<< "    Contact sweeps of processors    = " << flatOutput(w) << nl;
        }
        if (halo_->lending())
        {
            Info<< "    Chains lent, borrowed per proc. = "
                << r.label(iLentOut) << ", " << r.label(iLentIn) << nl;
        }
        if (contactsOnce_)
        {
            // the speed exchanges within the solves (parallelContacts once),
            // the wait for the other processors included
            Info<< "    Speed exchanges, time per proc. = "
                << r.label(iEx) << ", " << r[iExTime.min] << " - " << r[iExTime.max]
                << " s" << nl;
        }
    }
    else
    {
        // the solver's work: contact updates (contacts times their sweeps)
        Info<< "    Chain core time                 = " << coreTime_ << " s of "
            << cpuTime_ << " s" << nl
            << "    Contact sweeps                  = " << contactSweeps_ << nl;
    }
    if (coupled())
    {
        Info<< "    Segment volume, clipped at floor = " << segmentVolume_
            << ", " << clippedVolume_ << " m^3" << nl
            << "    Solids fraction max             = "
            << gMax(alphap_->primitiveField()) << nl;
    }
    ledger_.report(Info, e);
}


void Foam::chainCloud::writeFields() const
{
    Cloud<chainParcel>::writeFields();
    writeContactMemory();

    // ledger and injector state for restarts (global totals, master)
    dictionary d = ledger_.dict();
    d.add("nextChainId", nextChainId_);
    d.add("nCentresAtWall", returnReduce(nCentresAtWall_, sumOp<label>()));
    dictionary inj;
    for (const chainInjectionModel& m : injectors_)
    {
        dictionary s;
        m.writeState(s);
        inj.add(m.name(), s);
    }
    d.add("injectors", inj);

    IOdictionary io(ledgerIO(IOobject::NO_READ), d);
    io.regIOobject::writeObject
    (
        IOstream::ASCII,
        IOstream::currentVersion,
        mesh_.time().writeCompression(),
        true
    );
}

// ************************************************************************* //
