/*---------------------------------------------------------------------------*\
  chainFoam: chainHalo
\*---------------------------------------------------------------------------*/

#include "chainHalo.H"
#include "processorPolyPatch.H"
#include "processorCyclicPolyPatch.H"
#include "PstreamBuffers.H"
#include "UIPstream.H"
#include "UOPstream.H"
#include "triPointRef.H"
#include <array>
#include <chrono>
#include <set>

using namespace chainCore;

namespace Foam
{
namespace
{

// haloReach chains: the chains near a neighbour as capsules (each segment's
// ends and radius) with their fastest points' speeds, as sent to it
struct capsuleSet
{
    std::vector<double> v;          // per chain: speed
    std::vector<Vec3> lo, hi;       // the bounds of its capsules
    std::vector<size_t> first;      // its first capsule (one more: the end)
    std::vector<Vec3> a, b;         // per capsule: axis ends
    std::vector<double> r;          // radius

    capsuleSet() : first(1, 0) {}

    void add(const Chain& c, const double speed)
    {
        for (int i = 0; i < c.nSegments(); ++i)
        {
            addCapsule(c.segmentStart(i), c.segmentEnd(i), 0.5*c.segment(i).diameter);
        }
        endChain(speed);
    }

    //- A capsule of the chain being added, then the chain's end
    void addCapsule(const Vec3& s, const Vec3& e, const double ri)
    {
        if (a.size() == first.back())
        {
            lo.push_back(Vec3::Constant(GREAT));
            hi.push_back(Vec3::Constant(-GREAT));
        }
        a.push_back(s);
        b.push_back(e);
        r.push_back(ri);
        lo.back() = lo.back().cwiseMin(s.cwiseMin(e) - Vec3::Constant(ri));
        hi.back() = hi.back().cwiseMax(s.cwiseMax(e) + Vec3::Constant(ri));
    }
    void endChain(const double speed)
    {
        v.push_back(speed);
        first.push_back(a.size());
    }

    size_t size() const { return v.size(); }

    //- As numbers: per chain its speed, capsule count, then per capsule
    //  its ends and radius
    void pack(DynamicList<scalar>& out) const
    {
        for (size_t j = 0; j < size(); ++j)
        {
            out.append(v[j]);
            out.append(scalar(first[j + 1] - first[j]));
            for (size_t m = first[j]; m < first[j + 1]; ++m)
            {
                for (int x = 0; x < 3; ++x) out.append(a[m][x]);
                for (int x = 0; x < 3; ++x) out.append(b[m][x]);
                out.append(r[m]);
            }
        }
    }

    void unpack(const scalarList& in)
    {
        label i = 0;
        while (i < in.size())
        {
            const double speed = in[i];
            const label n = label(in[i + 1]);
            i += 2;
            for (label m = 0; m < n; ++m, i += 7)
            {
                addCapsule
                (
                    Vec3(in[i], in[i + 1], in[i + 2]),
                    Vec3(in[i + 3], in[i + 4], in[i + 5]),
                    in[i + 6]
                );
            }
            endChain(speed);
        }
    }

    //- Whether chain c (fastest point v) comes within (v + v_j) dt + gap
    //  of chain j of the set, j's capsules shifted by s, for one j
    bool meets
    (
        const capsuleSet& c, const Vec3& s, const double dt, const double gap
    ) const
    {
        // (c holds the one chain)
        for (size_t j = 0; j < size(); ++j)
        {
            const double reach = (c.v[0] + v[j])*dt + gap;
            const Vec3 l = lo[j] + s, h = hi[j] + s;
            if ((c.lo[0] - h).maxCoeff() > reach || (l - c.hi[0]).maxCoeff() > reach)
            {
                continue;
            }
            for (size_t i = 0; i < c.a.size(); ++i)
            {
                // (capsule i's box grown by the reach: a capsule of j
                // whose box lies outside it is farther than the reach, and
                // its distance is not needed)
                const Vec3 loI = c.a[i].cwiseMin(c.b[i]) - Vec3::Constant(c.r[i] + reach);
                const Vec3 hiI = c.a[i].cwiseMax(c.b[i]) + Vec3::Constant(c.r[i] + reach);
                for (size_t m = first[j]; m < first[j + 1]; ++m)
                {
                    const Vec3 am = a[m] + s, bm = b[m] + s;
                    if
                    (
                        (am.cwiseMin(bm) - Vec3::Constant(r[m]) - hiI).maxCoeff() > 0
                     || (loI - am.cwiseMax(bm) - Vec3::Constant(r[m])).maxCoeff() > 0
                    )
                    {
                        continue;
                    }
                    const double d = closestPoints(c.a[i], c.b[i], am, bm).distance
                        - c.r[i] - r[m];
                    if (d < reach) return true;
                }
            }
        }
        return false;
    }
};


// Whether chain c with fastest point v comes within (v + v_j) dt + gap of
// a chain j of the set, across each combination of the periodic shifts
// (-1, 0, +1 times each)
bool meetsAny
(
    const Chain& c,
    const double v,
    const capsuleSet& set,
    const double dt,
    const double gap,
    const std::vector<Vec3>& shifts
)
{
    capsuleSet one;
    one.add(c, v);
    int combinations = 1;
    for (size_t k = 0; k < shifts.size(); ++k) combinations *= 3;
    for (int m = 0; m < combinations; ++m)
    {
        Vec3 s = Vec3::Zero();
        int code = m;
        for (const Vec3& shift : shifts)
        {
            s += double(code % 3 - 1)*shift;
            code /= 3;
        }
        if (set.meets(one, s, dt, gap)) return true;
    }
    return false;
}

} // End namespace
} // End namespace Foam

// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::chainHalo::chainHalo(const fvMesh& mesh)
:
    mesh_(mesh)
{
    build();
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::chainHalo::build()
{
    const label me = Pstream::myProcNo(), np = Pstream::nProcs();
    const pointField& pts = mesh_.points();
    const faceList& fs = mesh_.faces();

    // every processor's own processor faces (not the cyclic ones, whose
    // far side is elsewhere), as points, to everyone
    List<List<pointField>> all(np);
    {
        DynamicList<pointField> mine;
        for (const polyPatch& pp : mesh_.boundaryMesh())
        {
            if (!isA<processorPolyPatch>(pp) || isA<processorCyclicPolyPatch>(pp)) continue;
            forAll(pp, facei) mine.append(fs[pp.start() + facei].points(pts));
        }
        all[me].transfer(mine);
    }
    Pstream::gatherList(all);
    Pstream::scatterList(all);

    procs_.setSize(np - 1);
    faces_.setSize(np - 1);
    theirFaces_.setSize(np - 1);
    bounds_.setSize(np - 1);
    faceTris_.setSize(np - 1);
    tris_.setSize(np - 1);
    label k = 0;
    for (label q = 0; q < np; ++q)
    {
        if (q == me) continue;
        procs_[k] = q;
        DynamicList<label> faces;
        for (const polyPatch& pp : mesh_.boundaryMesh())
        {
            if (!isA<processorPolyPatch>(pp)) continue;
            if (refCast<const processorPolyPatch>(pp).neighbProcNo() != q) continue;
            forAll(pp, facei) faces.append(pp.start() + facei);
        }
        faces_[k].transfer(faces);
        theirFaces_[k] = all[q];
        boundBox bb;
        for (const label facei : faces_[k])
        {
            for (const label pi : fs[facei]) bb.add(pts[pi]);
        }
        for (const pointField& f : theirFaces_[k]) bb.add(f);
        bounds_[k] = bb;

        // their triangles, once
        DynamicList<faceTriangles> ft;
        DynamicList<FixedList<point, 3>> tris;
        auto addFace = [&](const UList<point>& fp)
        {
            faceTriangles t;
            t.centre = face(identity(fp.size())).centre(fp);
            t.radius = 0;
            for (const point& x : fp) t.radius = max(t.radius, mag(x - t.centre));
            t.first = tris.size();
            if (fp.size() == 3)
            {
                tris.append(FixedList<point, 3>({fp[0], fp[1], fp[2]}));
            }
            else
            {
                forAll(fp, i)
                {
                    tris.append(FixedList<point, 3>({fp[i], fp.fcValue(i), t.centre}));
                }
            }
            t.n = tris.size() - t.first;
            ft.append(t);
        };
        // (a face of ours towards q is one of q's own too, its points
        // reversed: once, as ours; on 2 processors every one of q's, which
        // doubled the distances' work)
        auto corners = [](const UList<point>& fp)
        {
            std::vector<std::array<scalar, 3>> c(size_t(fp.size()));
            forAll(fp, i) c[size_t(i)] = {fp[i].x(), fp[i].y(), fp[i].z()};
            std::sort(c.begin(), c.end());
            return c;
        };
        std::set<std::vector<std::array<scalar, 3>>> ours;
        for (const label facei : faces_[k])
        {
            const pointField fp(fs[facei].points(pts));
            addFace(fp);
            ours.insert(corners(fp));
        }
        for (const pointField& f : theirFaces_[k])
        {
            if (!ours.count(corners(f))) addFace(f);
        }
        faceTris_[k].transfer(ft);
        tris_[k].transfer(tris);
        ++k;
    }
    grids_.setSize(procs_.size());
    forAll(procs_, q) binFaces(q);
    send_.setSize(procs_.size());
    recvStart_.setSize(procs_.size(), 0);
    recvCount_.setSize(procs_.size(), 0);
    lentOut_.setSize(procs_.size());
    lentIn_.setSize(procs_.size());
    pairedIn_.setSize(procs_.size());
    stateOut_.setSize(procs_.size());
    stateIn_.setSize(procs_.size());
    if (lend_.size() != procs_.size()) lend_.setSize(procs_.size(), scalar(0));
}


Foam::boundBox Foam::chainHalo::reachBox(const label q, const scalar far) const
{
    boundBox bb(bounds_[q]);
    bb.min() -= vector::uniform(far);
    bb.max() += vector::uniform(far);
    return bb;
}


void Foam::chainHalo::binFaces(const label q)
{
    // each face by its centre, in cubes of the largest face's radius at
    // least, at most 64 per direction
    const List<faceTriangles>& fs = faceTris_[q];
    faceGrid& g = grids_[q];
    g.bins.clear();
    g.n = 0;
    g.rMax = 0;
    if (fs.empty()) return;
    boundBox bb;
    for (const faceTriangles& f : fs)
    {
        bb.add(f.centre);
        g.rMax = max(g.rMax, f.radius);
    }
    const vector span = bb.span();
    g.h = max(g.rMax, cmptMax(span)/64);
    if (!(g.h > 0)) g.h = 1;
    g.origin = bb.min();
    for (direction i = 0; i < 3; ++i)
    {
        g.n[i] = max(label(1), label(std::ceil(span[i]/g.h)));
    }
    List<DynamicList<label>> bins(g.n[0]*g.n[1]*g.n[2]);
    forAll(fs, fi)
    {
        label b[3];
        for (direction i = 0; i < 3; ++i)
        {
            b[i] = min(g.n[i] - 1, label(std::floor((fs[fi].centre[i] - g.origin[i])/g.h)));
        }
        bins[(b[2]*g.n[1] + b[1])*g.n[0] + b[0]].append(fi);
    }
    g.bins.setSize(bins.size());
    forAll(bins, b) g.bins[b].transfer(bins[b]);
}


template<class Visit>
bool Foam::chainHalo::forFacesNear
(
    const point& p,
    const label q,
    const scalar& d,
    const Visit& visit
) const
{
    // the bins ring by ring about p's (nearest) bin, while a bin r rings
    // out, which lies more than (r - 1) h from p, can hold the centre of a
    // face whose sphere comes within d (read afresh each ring) of p: within
    // d + rMax; true as soon as visit(face) is
    const faceGrid& g = grids_[q];
    if (g.bins.empty()) return false;
    label c[3];
    for (direction i = 0; i < 3; ++i)
    {
        const scalar x = std::floor((p[i] - g.origin[i])/g.h);
        c[i] = (x < 0) ? 0 : (x > scalar(g.n[i] - 1)) ? g.n[i] - 1 : label(x);
    }
    auto bin = [&](const label i, const label j, const label k)
    {
        for (const label fi : g.bins[(k*g.n[1] + j)*g.n[0] + i])
        {
            if (visit(faceTris_[q][fi])) return true;
        }
        return false;
    };
    const label nRings = max(g.n[0], max(g.n[1], g.n[2]));
    for (label r = 0; r < nRings && scalar(r - 1)*g.h < d + g.rMax; ++r)
    {
        for (label k = max(label(0), c[2] - r); k <= min(g.n[2] - 1, c[2] + r); ++k)
        {
            for (label j = max(label(0), c[1] - r); j <= min(g.n[1] - 1, c[1] + r); ++j)
            {
                // the ring: every i where j or k is on it, else its ends
                if (mag(k - c[2]) == r || mag(j - c[1]) == r)
                {
                    for
                    (
                        label i = max(label(0), c[0] - r);
                        i <= min(g.n[0] - 1, c[0] + r);
                        ++i
                    )
                    {
                        if (bin(i, j, k)) return true;
                    }
                }
                else
                {
                    if (c[0] - r >= 0 && bin(c[0] - r, j, k)) return true;
                    if (c[0] + r < g.n[0] && bin(c[0] + r, j, k)) return true;
                }
            }
        }
    }
    return false;
}


bool Foam::chainHalo::nearestFace
(
    const point& p,
    const label q,
    scalar& d,
    const scalar enough
) const
{
    const List<FixedList<point, 3>>& tris = tris_[q];
    return forFacesNear
    (
        p, q, d,
        [&](const faceTriangles& f)
        {
            // no point of the face is nearer than its sphere
            if (!(mag(p - f.centre) - f.radius < d)) return false;
            for (label t = f.first; t < f.first + f.n; ++t)
            {
                const FixedList<point, 3>& v = tris[t];
                d = min(d, triPointRef(v[0], v[1], v[2]).nearestPoint(p).distance());
            }
            return d < enough;
        }
    );
}


Foam::scalar Foam::chainHalo::pointDistance
(
    const point& p,
    const label q,
    const scalar far
) const
{
    if (bounds_[q].empty() || !reachBox(q, far).contains(p)) return GREAT;
    scalar d = far;
    nearestFace(p, q, d, -1);
    return (d < far) ? d : GREAT;
}


void Foam::chainHalo::balance(const scalar work, const scalar nChains)
{
    if (!lending()) return;
    const label me = Pstream::myProcNo();
    List<FixedList<scalar, 2>> all(Pstream::nProcs());
    all[me] = FixedList<scalar, 2>({work, nChains});
    Pstream::gatherList(all);
    Pstream::scatterList(all);
    forAll(procs_, q)
    {
        lend_[q] = 0;
        // (a processor meeting this one at a corner only: none)
        if (faces_[q].empty()) continue;
        const label p0 = min(me, procs_[q]), p1 = max(me, procs_[q]);
        // the chains lent from p0 to p1 now, as both count them
        const scalar now = scalar(lentOut_[q].size()) - scalar(lentIn_[q].size());
        const scalar lent = (me == p0) ? now : -now;
        const scalar w0 = all[p0][0], w1 = all[p1][0];
        const scalar perChain = (w0 + w1)/max(all[p0][1] + all[p1][1], scalar(1));
        if (!(perChain > 0)) { lend_[q] = lent; continue; }
        lend_[q] = lent + lendGain_*0.5*(w0 - w1)/perChain;
    }
}


void Foam::chainHalo::setLend(const labelList& procs, const scalarList& lend)
{
    forAll(procs, i)
    {
        const label q = procs_.find(procs[i]);
        if (q >= 0 && i < lend.size()) lend_[q] = lend[i];
    }
}


Foam::label Foam::chainHalo::nLentOut() const
{
    label n = 0;
    for (const labelList& l : lentOut_) n += l.size();
    return n;
}


Foam::label Foam::chainHalo::nLentIn() const
{
    label n = 0;
    for (const labelList& l : lentIn_) n += l.size();
    return n;
}


void Foam::chainHalo::roles
(
    const label nCore,
    const label firstGhost,
    std::vector<char>& advanced,
    std::vector<char>& shared
) const
{
    // advanced here: the owned chains the core holds but those lent out,
    // and those lent here; shared: a copy in another processor's core
    // (the ghosts but those their lender set aside, the chains sent)
    advanced.assign(size_t(nCore), 0);
    shared.assign(size_t(nCore), 0);
    for (label k = 0; k < firstGhost; ++k) advanced[size_t(k)] = 1;
    for (const label k : lentOutCore_) advanced[size_t(k)] = 0;
    forAll(procs_, q)
    {
        for (const label k : lentIn_[q]) advanced[size_t(k)] = 1;
        for (const label k : pairedIn_[q]) shared[size_t(k)] = 1;
        for (const label k : send_[q]) shared[size_t(k)] = 1;
    }
}


Foam::scalar Foam::chainHalo::distance
(
    const Chain& c,
    const label q,
    const scalar far,
    const scalar enough
) const
{
    if (bounds_[q].empty()) return GREAT;
    // the chain's points (its segments' ends and centres) within the faces'
    // bounds grown by far (a point outside is farther from every face)
    const boundBox bb(reachBox(q, far));
    const label nPoints = 3*c.nSegments();
    FixedList<point, 48> small;
    std::vector<point> large(nPoints > small.size() ? size_t(nPoints) : 0);
    point* p = large.empty() ? small.begin() : large.data();
    label np = 0;
    for (int i = 0; i < c.nSegments(); ++i)
    {
        for (const Vec3& x : {c.segmentStart(i), c.centre(i), c.segmentEnd(i)})
        {
            const point y(x.x(), x.y(), x.z());
            if (bb.contains(y)) p[np++] = y;
        }
    }
    if (np == 0) return GREAT;
    // one search of the faces about the mass centre for all the points:
    // every point lies within the chain's extent e of it, so a face nearer
    // a point than the nearest found so far (d) has its centre within
    // d + e + its radius of the mass centre, and a face whose sphere is
    // farther than d from a point is passed over for it (the same faces'
    // triangles for each point as a search from each point in turn, and
    // the same smallest distance: a third of the searches' time)
    const Vec3 xm = c.massCentre();
    const point pm(xm.x(), xm.y(), xm.z());
    const scalar extent = c.extent(xm);
    const List<FixedList<point, 3>>& tris = tris_[q];
    scalar near = far;
    scalar reach = far + extent;
    forFacesNear
    (
        pm, q, reach,
        [&](const faceTriangles& f)
        {
            if (!(mag(pm - f.centre) - f.radius < reach)) return false;
            for (label k = 0; k < np; ++k)
            {
                if (!(mag(p[k] - f.centre) - f.radius < near)) continue;
                for (label t = f.first; t < f.first + f.n; ++t)
                {
                    const FixedList<point, 3>& v = tris[t];
                    near = min(near, triPointRef(v[0], v[1], v[2]).nearestPoint(p[k]).distance());
                }
                if (near < enough) return true;
            }
            reach = near + extent;
            return false;
        }
    );
    return (near < far) ? near : GREAT;
}


Foam::label Foam::chainHalo::exchange
(
    const std::vector<Chain>& owned,
    const labelList& ownedIds,
    const scalarList& speed,
    const scalar base,
    const scalar dt,
    const label firstGhost,
    std::vector<Chain>& ghosts,
    DynamicList<label>& ghostIds
)
{
    const label me = Pstream::myProcNo();
    scalar V = 0;
    forAll(speed, k) V = max(V, speed[k]);
    reduce(V, maxOp<scalar>());

    // 0. the chains lent to each neighbour (balance()): those whose mass
    //    centres lie nearest the boundary, up to 16 reaches deep, none
    //    within reach of a third processor (it holds them as ghosts of
    //    this one, refreshed from here) nor lent twice. D: the depth lent
    //    (the distance of the first mass centre beyond those lent), by
    //    which the chains sent reach farther. Dg: the distance of the
    //    nearest mass centre of a chain still advanced here (D, or nearer
    //    a chain near a third processor, not lent), by which the
    //    neighbour's ghosts' reach is shortened (the chains it advances
    //    cannot meet ours nearer), and short of which a lent chain is set
    //    aside
    scalarList dOut(procs_.size(), scalar(0)), dIn(procs_.size(), scalar(0));
    scalarList dGhost(procs_.size(), scalar(0));
    List<char> isLent(label(owned.size()), char(0));
    // the chains to lend to q now (negative: q lends here)
    auto lendTo = [&](const label q)
    {
        return (me < procs_[q]) ? lend_[q] : -lend_[q];
    };
    // (per neighbour lent to: the chains within far of the boundary, by
    // their distances, nearest first)
    List<DynamicList<std::pair<scalar, label>>> nearOf(procs_.size());
    const scalar far = 16*(base + 2*V*dt);
    forAll(procs_, q)
    {
        lentOut_[q].clear();
        const scalar s = lendTo(q);
        const label n = (lending() && s >= 0.5) ? label(std::lround(s)) : 0;
        if (n == 0) continue;
        auto third = [&](const label k)
        {
            const scalar reach = 2*(base + (speed[k] + V)*dt);
            forAll(procs_, r)
            {
                if (r != q && distance(owned[k], r, reach, reach) < reach) return true;
            }
            return false;
        };
        DynamicList<std::pair<scalar, label>>& near = nearOf[q];
        for (size_t k = 0; k < owned.size(); ++k)
        {
            if (isLent[label(k)]) continue;
            const Vec3 x = owned[k].massCentre();
            const scalar d = pointDistance(point(x.x(), x.y(), x.z()), q, far);
            if (d < far) near.append({d, label(k)});
        }
        std::sort(near.begin(), near.end());
        DynamicList<std::pair<scalar, label>> lent(n);
        dGhost[q] = far;
        label i = 0;
        for (; i < near.size() && lent.size() < n; ++i)
        {
            if (third(near[i].second)) dGhost[q] = min(dGhost[q], near[i].first);
            else lent.append(near[i]);
        }
        dOut[q] = (i < near.size()) ? near[i].first : far;
        dGhost[q] = min(dGhost[q], dOut[q]);
        DynamicList<label> out(lent.size());
        for (const auto& e : lent)
        {
            const label k = e.second;
            out.append(k);
            // a lent chain whose mass centre lies more than its reach and
            // an extent (reach + base) nearer the boundary than Dg cannot
            // meet a chain advanced here: set aside
            isLent[k] = (e.first < dGhost[q] - (2*base + (speed[k] + V)*dt)) ? 2 : 1;
        }
        lentOut_[q].transfer(out);
    }
    if (chainReach())
    {
        // haloReach chains: a lent chain is kept here only if its capsules
        // come within the two chains' travel and the gap of a chain
        // advanced here (one not lent; where a neighbour lends to this
        // processor too, the rule above: its chains are not known yet)
        bool lentIn = false;
        forAll(procs_, q) lentIn = lentIn || (lending() && lendTo(q) <= -0.5);
        if (!lentIn)
        {
            // (the chains advanced here that can meet one lent to q: their
            // mass centres within 2 base + 2 V dt + the gap of its, so
            // within dOut + that of the boundary with q, a distance from a
            // set changing no faster than the point; all of them where that
            // is beyond the distances known, far, or with periodic images)
            const scalar meet = 2*base + 2*V*dt + chainGap_;
            bool all = !shifts_.empty();
            forAll(procs_, q)
            {
                if (!lentOut_[q].empty() && !(dOut[q] + meet < far)) all = true;
            }
            List<char> near(isLent.size(), char(all));
            if (!all)
            {
                forAll(procs_, q)
                {
                    if (lentOut_[q].empty()) continue;
                    for (const auto& e : nearOf[q])
                    {
                        if (!(e.first < dOut[q] + meet)) break;
                        near[e.second] = 1;
                    }
                }
            }
            capsuleSet advanced;
            forAll(isLent, k)
            {
                if (!isLent[k] && near[k]) advanced.add(owned[k], speed[k]);
            }
            forAll(isLent, k)
            {
                if (!isLent[k]) continue;
                isLent[k] = meetsAny(owned[k], speed[k], advanced, dt, chainGap_, shifts_) ? 1 : 2;
            }
        }
    }
    // the chain core's index of each owned chain (-1 - j: aside_[j])
    labelList coreOf(label(owned.size()));
    {
        DynamicList<label> kept(label(owned.size())), aside;
        aside_.clear();
        forAll(coreOf, k)
        {
            if (isLent[k] == 2)
            {
                coreOf[k] = -1 - aside.size();
                aside.append(k);
                aside_.push_back(owned[k]);
            }
            else
            {
                coreOf[k] = kept.size();
                kept.append(k);
            }
        }
        keptOwned_.transfer(kept);
        asideOwned_.transfer(aside);
    }

    // 1. the chains that could meet one of q's at the fastest speed of all
    //    (reach base + (v_k + V) dt, and D farther), and the fastest of
    //    them: any chain of q that can meet one of ours is among q's such
    //    chains, so the fastest of those bounds its speed
    // (each candidate's distance, found once: the nearest of its points
    // within the larger reach, or, without lending, the first within
    // base + v_k dt, which passes both tests)
    List<DynamicList<label>> candidates(procs_.size());
    List<DynamicList<scalar>> distances(procs_.size());
    scalarList vOut(procs_.size(), scalar(0)), vIn(procs_.size(), scalar(0));
    forAll(procs_, q)
    {
        for (size_t k = 0; k < owned.size(); ++k)
        {
            if (isLent[label(k)]) continue;
            const scalar reach = base + (speed[k] + V)*dt + dOut[q];
            const scalar enough = lending() ? scalar(-1) : base + speed[k]*dt;
            const scalar d = distance(owned[k], q, reach, enough);
            if (!(d < reach)) continue;
            candidates[q].append(label(k));
            distances[q].append(d);
            vOut[q] = max(vOut[q], speed[k]);
        }
        for (const label k : lentOut_[q]) vOut[q] = max(vOut[q], speed[k]);
    }
    // (haloReach chains: and the candidates as capsules, with their speeds;
    // q's that come in are those it advances near this side, to which
    // the chains lent to q are added)
    List<capsuleSet> theirs(chainReach() ? procs_.size() : 0);
    {
        PstreamBuffers bufs(Pstream::commsTypes::nonBlocking);
        forAll(procs_, q)
        {
            UOPstream os(procs_[q], bufs);
            os << vOut[q] << dGhost[q];
            if (chainReach())
            {
                capsuleSet mine;
                for (const label k : candidates[q]) mine.add(owned[k], speed[k]);
                DynamicList<scalar> data;
                mine.pack(data);
                os << scalarList(data);
            }
        }
        bufs.finishedSends();
        forAll(procs_, q)
        {
            UIPstream is(procs_[q], bufs);
            is >> vIn[q] >> dIn[q];
            if (chainReach())
            {
                scalarList data;
                is >> data;
                theirs[q].unpack(data);
                for (const label k : lentOut_[q]) theirs[q].add(owned[k], speed[k]);
            }
        }
    }

    // 2. the chains lent, then those of the others within
    //    base + (v_k + v_q) dt, v_q the fastest of q's candidates, of what
    //    q advances (D farther, q's Dg nearer): sent whole
    PstreamBuffers bufs(Pstream::commsTypes::nonBlocking);
    label nSent = 0;
    sentTo_.assign(owned.size(), {});
    forAll(procs_, q)
    {
        DynamicList<label> send;
        DynamicList<label> ids;
        DynamicList<label> lent;
        std::vector<double> data;
        DynamicList<label> stateOut;
        for (const label k : lentOut_[q])
        {
            if (coreOf[k] >= 0) send.append(coreOf[k]);
            ids.append(ownedIds[k]);
            // 1: kept in the chain core here (a ghost), 2: set aside
            lent.append(coreOf[k] >= 0 ? 1 : 2);
            owned[k].pack(data);
        }
        forAll(candidates[q], i)
        {
            const label k = candidates[q][i];
            const scalar reach = base + (speed[k] + vIn[q])*dt + dOut[q] - dIn[q];
            if (!(distances[q][i] < reach)) continue;
            if
            (
                chainReach()
             && !meetsAny(owned[k], speed[k], theirs[q], dt, chainGap_, shifts_)
            )
            {
                continue;
            }
            send.append(coreOf[k]);
            ids.append(ownedIds[k]);
            lent.append(0);
            owned[k].pack(data);
            stateOut.append(coreOf[k]);
        }
        send_[q].transfer(send);
        stateOut_[q].transfer(stateOut);
        nSent += send_[q].size();
        // where the copies' speed changes of these chains will come in
        size_t off = 0;
        for (const label k : send_[q])
        {
            sentTo_[k].push_back({q, off});
            off += size_t(owned[k].nDofs());
        }
        UOPstream os(procs_[q], bufs);
        os << labelList(ids) << labelList(lent)
           << scalarList(UList<scalar>(data.data(), label(data.size())));
    }
    bufs.finishedSends();
    {
        bool single = true;
        for (const auto& to : sentTo_) single = single && to.size() <= 1;
        // one reduction for both choices, the same on every processor: 2
        // where one round does and every other processor is a neighbour
        // (the halves of the exchange), 1 where one round does
        label how = single ? (procs_.size() == Pstream::nProcs() - 1 ? 2 : 1) : 0;
        reduce(how, minOp<label>());
        singleRound_ = (how >= 1);
        halves_ = (how == 2);
    }

    label next = firstGhost - asideOwned_.size();
    forAll(procs_, q)
    {
        UIPstream is(procs_[q], bufs);
        labelList ids, lent;
        scalarList data;
        is >> ids >> lent >> data;
        recvStart_[q] = next;
        recvCount_[q] = ids.size();
        const double* p = data.cdata();
        DynamicList<label> in, stateIn, paired(ids.size());
        forAll(ids, i)
        {
            ghosts.push_back(Chain::unpack(p));
            ghostIds.append(ids[i]);
            (lent[i] ? in : stateIn).append(next + i);
            if (lent[i] != 2) paired.append(next + i);
        }
        next += ids.size();
        lentIn_[q].transfer(in);
        pairedIn_[q].transfer(paired);
        // the state: of the ghosts from q, and of the chains lent to q
        for (const label k : lentOut_[q]) stateIn.append(coreOf[k]);
        stateIn_[q].transfer(stateIn);
    }
    // and to q the state of those it lent here
    forAll(procs_, q)
    {
        for (const label k : lentIn_[q]) stateOut_[q].append(k);
    }
    lentOutCore_.clear();
    forAll(procs_, q)
    {
        for (const label k : lentOut_[q])
        {
            if (coreOf[k] >= 0) lentOutCore_.append(coreOf[k]);
        }
    }
    agreeRefreshSizes(owned, ghosts, firstGhost);
    return nSent;
}


void Foam::chainHalo::agreeRefreshSizes
(
    const std::vector<Chain>& owned,
    const std::vector<Chain>& ghosts,
    const label firstGhost
)
{
    // refresh() sends messages whose lengths both sides take from their
    // own copies of the chains: MPI stops a run on a longer message than
    // the receive, not on a shorter one. Each side's lengths, to and from
    // each neighbour, are compared with the neighbour's once here, so that
    // copies of different structures are an error, not a silent misread
    // (the chain core's index k: owned chain, ghost from firstGhost less
    // the chains set aside, or aside_[-1 - k])
    const label nKept = keptOwned_.size();
    auto chainAt = [&](const label k) -> const Chain&
    {
        if (k < 0) return aside_[size_t(-1 - k)];
        if (k < nKept) return owned[size_t(keptOwned_[k])];
        return ghosts[size_t(k - (firstGhost - asideOwned_.size()))];
    };
    refreshSize_.setSize(procs_.size());
    PstreamBuffers bufs(Pstream::commsTypes::nonBlocking);
    forAll(procs_, q)
    {
        FixedList<label, 4>& n = refreshSize_[q];
        n = 0;
        for (const label k : stateOut_[q]) n[0] += chainAt(k).motionSize();
        for (const label k : stateIn_[q]) n[1] += chainAt(k).motionSize();
        // (the loads go from the owner to every holder, without lending
        // only: a chain lent and set aside has none, and the cloud refuses
        // forces with lending)
        if (lending())
        {
            n[2] = -1;
            n[3] = -1;
        }
        else
        {
            for (const label k : send_[q]) n[2] += 6*chainAt(k).nSegments();
            for (label k = 0; k < recvCount_[q]; ++k)
            {
                n[3] += 6*chainAt(recvStart_[q] + k).nSegments();
            }
        }
        UOPstream os(procs_[q], bufs);
        os << n;
    }
    bufs.finishedSends();
    forAll(procs_, q)
    {
        UIPstream is(procs_[q], bufs);
        FixedList<label, 4> theirs;
        is >> theirs;
        const FixedList<label, 4>& n = refreshSize_[q];
        if (theirs[0] != n[1] || theirs[1] != n[0] || theirs[2] != n[3] || theirs[3] != n[2])
        {
            FatalErrorInFunction
                << "Processor " << Pstream::myProcNo() << " and its neighbour "
                << procs_[q] << " disagree on the chains they share: the"
                << " motion to it " << n[0] << " numbers (it expects "
                << theirs[1] << "), from it " << n[1] << " (it sends "
                << theirs[0] << "); the loads to it " << n[2]
                << " (it expects " << theirs[3] << "), from it " << n[3]
                << " (it sends " << theirs[2] << ")" << nl
                << "    A ghost chain differs in structure from its owner's"
                << " chain: the halo's copies would be misread"
                << exit(FatalError);
        }
    }
}


Foam::List<Foam::List<Foam::scalarList>> Foam::chainHalo::returnLent
(
    const std::function<void(label, DynamicList<scalar>&)>& values
) const
{
    // the borrower sends, for each chain lent to it (in the order the
    // lender sent them), its number of segments and the values; lentIn_[q]
    // and the lender's lentOut_[q] list the same chains in the same order
    PstreamBuffers bufs(Pstream::commsTypes::nonBlocking);
    forAll(procs_, q)
    {
        DynamicList<scalar> data;
        for (const label k : lentIn_[q])
        {
            const label at = data.size();
            data.append(0);
            values(k, data);
            data[at] = scalar(data.size() - at - 1);
        }
        UOPstream os(procs_[q], bufs);
        os << data;
    }
    bufs.finishedSends();
    List<List<scalarList>> back(procs_.size());
    forAll(procs_, q)
    {
        UIPstream is(procs_[q], bufs);
        scalarList data;
        is >> data;
        back[q].setSize(lentOut_[q].size());
        label i = 0;
        forAll(back[q], j)
        {
            if (i >= data.size())
            {
                FatalErrorInFunction
                    << "Processor " << procs_[q] << " returned the values of "
                    << j << " of the " << lentOut_[q].size()
                    << " chains lent to it" << abort(FatalError);
            }
            const label n = label(data[i++]);
            back[q][j] = SubList<scalar>(data, n, i);
            i += n;
        }
    }
    return back;
}


void Foam::chainHalo::refresh(ChainSystem& sys, const part what) const
{
    // the sizes are known to both sides (the copies have their owners'
    // structure): the messages go straight, without PstreamBuffers' round
    // of sizes and its streams (the state before every sub-step was a
    // 68 kB stream with the loads and contact forces, which a ghost's
    // sub-step sets anew or does not change: 2.4 times the motion alone)
    // (the motion of the ghosts and the chains lent out changes: the chain
    // core scans those again, not all)
    // (the messages from the chains as they are; only their unpacking
    // changes chains, and names those it changed)
    const std::vector<Chain>& chains = static_cast<const ChainSystem&>(sys).chains();
    refreshOut_.setSize(procs_.size());
    refreshIn_.setSize(procs_.size());
    // (the lengths agreed with the neighbours by exchange(): a chain
    // changed since in structure is an error, before anything is sent)
    const bool state = (what == part::state);
    forAll(procs_, q)
    {
        std::vector<double>& o = refreshOut_[q];
        o.clear();
        if (state)
        {
            for (const label k : stateOut_[q]) chains[k].packMotion(o);
        }
        else
        {
            for (const label k : send_[q]) chains[k].packLoads(o);
        }
        const label agreed = refreshSize_[q][state ? 0 : 2];
        if (agreed < 0)
        {
            FatalErrorInFunction
                << "The loads of the halo's chains are refreshed only without"
                << " lending (chainDynamics/lendChains none)"
                << exit(FatalError);
        }
        if (label(o.size()) != agreed)
        {
            FatalErrorInFunction
                << "Processor " << Pstream::myProcNo() << " would send "
                << o.size() << " numbers of its chains' "
                << (state ? "motion" : "loads") << " to processor "
                << procs_[q] << ", which expects " << agreed
                << ": a chain changed in structure since the halo was built"
                << exit(FatalError);
        }
        refreshIn_[q].resize(size_t(refreshSize_[q][state ? 1 : 3]));
    }
    transfer(refreshOut_, refreshIn_);
    sys.changeChains
    (
        [&](std::vector<Chain>& held) -> const std::vector<int>&
        {
            std::vector<int>& changed = refreshed_;
            changed.clear();
            forAll(procs_, q)
            {
                const double* p = refreshIn_[q].data();
                if (state)
                {
                    for (const label k : stateIn_[q])
                    {
                        Chain& c = (k >= 0) ? held[k] : aside_[size_t(-1 - k)];
                        c.unpackMotion(p);
                        if (k >= 0) changed.push_back(int(k));
                    }
                }
                else
                {
                    for (label k = 0; k < recvCount_[q]; ++k) held[recvStart_[q] + k].unpackLoads(p);
                }
            }
            return changed;
        }
    );
}


void Foam::chainHalo::transfer
(
    const List<std::vector<double>>& out,
    List<std::vector<double>>& in
) const
{
    UPstream::waitRequests(post(out, in));
}


Foam::label Foam::chainHalo::post
(
    const List<std::vector<double>>& out,
    List<std::vector<double>>& in
) const
{
    // in pieces below Open MPI's shared-memory eager limit (4 kB): a
    // larger message waits for a rendezvous, which took 15 us against 3
    // for one below it (two 4.8 kB transfers and an all-reduce between the
    // 2 ranks of this machine, alternating)
    const int tag = 1729;
    const size_t piece = 480;
    const label start = UPstream::nRequests();
    forAll(procs_, q)
    {
        for (size_t i = 0; i < in[q].size(); i += piece)
        {
            const size_t n = std::min(piece, in[q].size() - i);
            UIPstream::read
            (
                UPstream::commsTypes::nonBlocking, procs_[q],
                reinterpret_cast<char*>(in[q].data() + i),
                std::streamsize(n*sizeof(double)), tag
            );
        }
    }
    forAll(procs_, q)
    {
        for (size_t i = 0; i < out[q].size(); i += piece)
        {
            const size_t n = std::min(piece, out[q].size() - i);
            UOPstream::write
            (
                UPstream::commsTypes::nonBlocking, procs_[q],
                reinterpret_cast<const char*>(out[q].data() + i),
                std::streamsize(n*sizeof(double)), tag
            );
        }
    }
    return start;
}


void Foam::chainHalo::packSingle
(
    const std::vector<Chain>& chains,
    const std::function<double*(int)>& delta,
    const double* x
)
{
    // to each neighbour: the changes here of its chains (their ghosts
    // here), then those of the chains sent to it (the only other copy);
    // from it the same of ours and of its own, as long
    out_.setSize(procs_.size());
    recv_.setSize(procs_.size());
    forAll(procs_, q)
    {
        std::vector<double>& o = out_[q];
        o.clear();
        auto put = [&](const label k)
        {
            const double* d = delta(int(k));
            o.insert(o.end(), d, d + chains[k].nDofs());
        };
        for (const label k : pairedIn_[q]) put(k);
        for (const label k : send_[q]) put(k);
        if (x) o.push_back(*x);
        recv_[q].resize(o.size());
    }
}


const std::vector<const double*>& Foam::chainHalo::unpackSingle
(
    const std::vector<Chain>& chains,
    const std::function<double*(int)>& delta
)
{
    std::vector<const double*>& rest = recvRest_;
    rest.resize(procs_.size());
    forAll(procs_, q)
    {
        const double* p = recv_[q].data();
        auto take = [&](const label k)
        {
            double* d = delta(int(k));
            for (int j = 0; j < chains[k].nDofs(); ++j) d[j] = *p++;
        };
        for (const label k : send_[q]) take(k);
        for (const label k : pairedIn_[q]) take(k);
        rest[q] = p;
    }
    return rest;
}


void Foam::chainHalo::sumChanges
(
    const std::vector<Chain>& chains,
    const std::function<double*(int)>& delta
)
{
    const auto t0 = std::chrono::steady_clock::now();
    const label nq = procs_.size();
    out_.setSize(nq);
    recv_.setSize(nq);
    back_.setSize(nq);
    auto clocked = [&]()
    {
        ++nExchanges_;
        exchangeTime_ +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };

    if (singleRound_)
    {
        packSingle(chains, delta, nullptr);
        transfer(out_, recv_);
        unpackSingle(chains, delta);
        clocked();
        return;
    }

    // 1. each ghost's change to its owner
    forAll(procs_, q)
    {
        std::vector<double>& o = out_[q];
        o.clear();
        for (const label k : pairedIn_[q])
        {
            const double* d = delta(int(k));
            o.insert(o.end(), d, d + chains[k].nDofs());
        }
        back_[q].resize(o.size());
        size_t n = 0;
        for (const label k : send_[q]) n += size_t(chains[k].nDofs());
        recv_[q].resize(n);
    }
    transfer(out_, recv_);

    // 2. to each holder of a copy: the owner's change and those of the
    //    other copies
    forAll(procs_, q)
    {
        std::vector<double>& o = out_[q];
        o.clear();
        for (const label k : send_[q])
        {
            const double* d = delta(int(k));
            for (int j = 0; j < chains[k].nDofs(); ++j)
            {
                double v = d[j];
                for (const auto& w : sentTo_[k])
                {
                    if (w.first != q) v += recv_[w.first][w.second + j];
                }
                o.push_back(v);
            }
        }
    }
    // the owners: the sum of their copies' changes
    forAll(procs_, q)
    {
        for (const label k : send_[q])
        {
            if (sentTo_[k].front().first != q) continue;    // once per chain
            double* d = delta(int(k));
            for (int j = 0; j < chains[k].nDofs(); ++j)
            {
                double v = 0;
                for (const auto& w : sentTo_[k]) v += recv_[w.first][w.second + j];
                d[j] = v;
            }
        }
    }
    transfer(out_, back_);
    forAll(procs_, q)
    {
        const double* p = back_[q].data();
        for (const label k : pairedIn_[q])
        {
            double* d = delta(int(k));
            for (int j = 0; j < chains[k].nDofs(); ++j) d[j] = *p++;
        }
    }
    clocked();
}


Foam::scalar Foam::chainHalo::maxOver(const scalar x)
{
    return returnReduce(x, maxOp<scalar>());
}


void Foam::chainHalo::beginSum
(
    const std::vector<Chain>& chains,
    const std::function<double*(int)>& delta,
    const double x
)
{
    if (!halves_)
    {
        ChainSystem::Exchange::beginSum(chains, delta, x);
        return;
    }
    // as sumChanges' single round, x last
    const auto t0 = std::chrono::steady_clock::now();
    packSingle(chains, delta, &x);
    sumX_ = x;
    sumStart_ = post(out_, recv_);
    sumNext_ = sumStart_;
    exchangeTime_ +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}


bool Foam::chainHalo::ready()
{
    if (!halves_) return true;
    while (sumNext_ < UPstream::nRequests() && UPstream::finishedRequest(sumNext_))
    {
        ++sumNext_;
    }
    return sumNext_ >= UPstream::nRequests();
}


double Foam::chainHalo::endSum
(
    const std::vector<Chain>& chains,
    const std::function<double*(int)>& delta
)
{
    if (!halves_) return ChainSystem::Exchange::endSum(chains, delta);
    const auto t0 = std::chrono::steady_clock::now();
    UPstream::waitRequests(sumStart_);
    double x = sumX_;
    for (const double* p : unpackSingle(chains, delta)) x = std::max(x, *p);
    ++nExchanges_;
    exchangeTime_ +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return x;
}


// ************************************************************************* //
