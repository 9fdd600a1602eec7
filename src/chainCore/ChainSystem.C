/*---------------------------------------------------------------------------*\
  chainCore: ChainSystem
\*---------------------------------------------------------------------------*/

#include "ChainSystem.H"
#include <cstring>
#include <iterator>
#include <stdexcept>
#include <tuple>
#include <type_traits>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace chainCore
{

using RowMap = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>>;
using ConstRowMap = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>>;

namespace
{

// in sorted by bucket(x) (in [0, nb)), then by less within a bucket, into
// out: a counting sort on the bucket, then each bucket's few by insertion
// (a bucket of more than 16 by a sort); O(n) where the buckets hold a few
// each (a segment's candidates or contacts). count: scratch
template<class T, class Bucket, class Less>
void bucketSort
(
    const std::vector<T>& in,
    std::vector<T>& out,
    const size_t nb,
    Bucket&& bucket,
    Less&& less,
    std::vector<size_t>& count
)
{
    count.assign(nb + 1, 0);
    for (const T& x : in) ++count[bucket(x) + 1];
    for (size_t b = 1; b <= nb; ++b) count[b] += count[b - 1];
    out.resize(in.size());
    for (const T& x : in) out[count[bucket(x)]++] = x;
    // count[b] now ends bucket b
    size_t begin = 0;
    for (size_t b = 0; b < nb; ++b)
    {
        const size_t end = count[b];
        if (end - begin > 16)
        {
            std::sort(out.begin() + long(begin), out.begin() + long(end), less);
        }
        else
        {
            for (size_t i = begin + 1; i < end; ++i)
            {
                const T v = out[i];
                size_t j = i;
                for (; j > begin && less(v, out[j - 1]); --j) out[j] = out[j - 1];
                out[j] = v;
            }
        }
        begin = end;
    }
}

// Ask for the cache lines of n bytes from p, read soon, so that reads out
// of order overlap
inline void prefetchBytes(const void* p, const size_t n)
{
    const char* b = static_cast<const char*>(p);
    for (size_t o = 0; o < n; o += 64) __builtin_prefetch(b + o);
}

// the same for an object (a contact record, its points)
template<class T>
inline void prefetchContact(const T* p)
{
    prefetchBytes(p, sizeof(T));
}

// The box of a capsule with axis a-b, grown by grow on every side (the
// capsule's radius and half a gap: two capsules within the gap have
// overlapping boxes)
inline void capsuleBox(const Vec3& a, const Vec3& b, const double grow, Vec3& lo, Vec3& hi)
{
    const Vec3 g = Vec3::Constant(grow);
    lo = a.cwiseMin(b) - g;
    hi = a.cwiseMax(b) + g;
}

// Two boxes apart along one of the first nAxes axes
inline bool boxesApart
(
    const Vec3& loA, const Vec3& hiA, const Vec3& loB, const Vec3& hiB, const int nAxes
)
{
    for (int d = 0; d < nAxes; ++d)
    {
        if (loA(d) > hiB(d) || loB(d) > hiA(d)) return true;
    }
    return false;
}

} // End namespace

const std::vector<std::string>& SystemParameters::solvers()
{
    static const std::vector<std::string> names{"pgs", "nncg"};
    return names;
}

void SystemParameters::check() const
{
    auto fail = [](const std::string& entry, const std::string& rule)
    {
        throw InputError("entry '" + entry + "' is out of range: " + rule);
    };
    if (dim == Dimension::two && gravity.z() != 0) fail("gravity", "in 2D it must lie in the xy-plane");
    const std::vector<std::string>& valid = solvers();
    if (std::find(valid.begin(), valid.end(), solver) == valid.end())
    {
        std::string list;
        for (const std::string& v : valid) list += (list.empty() ? "" : ", ") + v;
        throw InputError("unknown solver '" + solver + "': valid are " + list);
    }
    if (maxIterations < 1) fail("maxIterations", ">= 1");
    if (!(tolerance > 0)) fail("tolerance", "> 0");
    if (maxImpactCuts < 0) fail("maxImpactCuts", ">= 0");
    if (!(maxStep > 0)) fail("maxStep", "> 0");
    if (!(motionFraction > 0 && motionFraction <= 4)) fail("motionFraction", "0 < f <= 4");
    if (!(springFraction > 0 && springFraction <= 1)) fail("springFraction", "0 < f <= 1");
    if (!(softFraction > 0 && softFraction <= 0.5)) fail("softFraction", "0 < f <= 0.5");
    if (!(searchMarginMax >= 1 && searchMarginMax <= 10)) fail("searchMarginMax", "1 <= f <= 10");
    contact.check();
}


ChainSystem::ChainSystem(const SystemParameters& p)
:
    p_(p)
{
    p_.check();
    model_ = ContactModel::New(p_.contactModel, p_.contact);
}


int ChainSystem::addChain(const Chain& c)
{
    if (c.dim() != p_.dim)
    {
        throw InputError("chain dimension differs from the system's");
    }
    c.check();
    chains_.push_back(c);
    indexDirty_ = true;
    dirty_ = true;
    return int(chains_.size()) - 1;
}


void ChainSystem::addPeriodic(const Vec3& shift, const Vec3& point)
{
    const double L = shift.norm();
    if (!(L > 0)) throw InputError("periodic shift must be non-zero");
    Periodic q;
    q.shift = shift;
    q.n = shift/L;
    q.lo = q.n.dot(point);
    q.hi = q.lo + L;
    periodic_.push_back(q);
    indexDirty_ = true;
    dirty_ = true;
}


void ChainSystem::clearChains()
{
    chains_.clear();
    clearContactMemory();
    indexDirty_ = true;
    dirty_ = true;
}


void ChainSystem::replaceChains
(
    std::vector<Chain> chains,
    const std::vector<int>& oldIndex
)
{
    if (oldIndex.size() != chains.size())
    {
        throw InputError("replaceChains: one old index per new chain expected");
    }
    auto firsts = [](const std::vector<Chain>& cs)
    {
        std::vector<uint64_t> f(cs.size() + 1, 0);
        for (size_t k = 0; k < cs.size(); ++k) f[k + 1] = f[k] + cs[k].nSegments();
        return f;
    };
    const std::vector<uint64_t> oldFirst = firsts(chains_), newFirst = firsts(chains);
    const uint64_t oldN = oldFirst.back(), newN = newFirst.back();
    std::vector<int> newOf(chains_.size(), -1);
    for (size_t k = 0; k < chains.size(); ++k)
    {
        const int o = oldIndex[k];
        if (o >= 0 && o < int(chains_.size())
         && chains_[o].nSegments() == chains[k].nSegments())
        {
            newOf[o] = int(k);
        }
    }
    // segment (or wall) number, old to new; false: not kept (the old
    // segments' new numbers in a table, once: a search of the chains' first
    // segments for each end of each key was most of the remapping)
    constexpr uint64_t gone = uint64_t(-1);
    std::vector<uint64_t> segNew(oldN, gone);
    for (size_t c = 0; c < chains_.size(); ++c)
    {
        if (newOf[c] < 0) continue;
        for (uint64_t s = oldFirst[c]; s < oldFirst[c + 1]; ++s)
        {
            segNew[s] = newFirst[size_t(newOf[c])] + (s - oldFirst[c]);
        }
    }
    auto mapNumber = [&](uint64_t s, uint64_t& out)
    {
        if (s >= oldN)
        {
            const uint64_t w = s - oldN;
            if (w >= walls_.size()) return false;
            out = newN + w;
            return true;
        }
        out = segNew[s];
        return out != gone;
    };
    auto remap = [&](KeyCache& m)
    {
        KeyCache out;
        out.reserve(m.size());
        for (const auto& kv : m)
        {
            const uint64_t a = kv.first >> 36;
            const uint64_t b = (kv.first >> 4) & 0xffffffffULL;
            const uint64_t f = kv.first & 15;
            uint64_t na, nb;
            if (a >= oldN || !mapNumber(a, na) || !mapNumber(b, nb)) continue;
            if (b < oldN && nb <= na) continue;         // the pair changed order
            out.insert((na << 36) | (nb << 4) | f, kv.second);
        }
        out.finish();
        m.swap(out);
    };
    remap(specCache_);
    remap(impactCache_);
    remap(history_);
    contacts_.clear();
    softContacts_.clear();
    chains_ = std::move(chains);
    indexDirty_ = true;
    dirty_ = true;
}


void ChainSystem::clearContactMemory()
{
    specCache_.clear();
    impactCache_.clear();
    history_.clear();
    contacts_.clear();
    softContacts_.clear();
}


ChainSystem::ContactMemory ChainSystem::contactMemory() const
{
    ContactMemory m;
    std::vector<std::pair<uint64_t, Vec3>>* parts[3] = {&m.speculative, &m.impact, &m.history};
    forEachContactMemory
    (
        [&](const int kind, const KeyCache::Entry& e) { parts[kind]->push_back(e); }
    );
    return m;
}


void ChainSystem::setContactMemory(const ContactMemory& m)
{
    specCache_ = KeyCache(m.speculative.begin(), m.speculative.end());
    impactCache_ = KeyCache(m.impact.begin(), m.impact.end());
    history_ = KeyCache(m.history.begin(), m.history.end());
}


size_t ChainSystem::mergeContactMemory(const ContactMemory& m)
{
    // (a key inserted twice keeps its first value: the own one)
    size_t taken = 0;
    // (appended and merged in place: the same as a cache rebuilt from the
    // whole memory and the extra, without copying the whole each step for
    // the few entries handed over)
    auto merge = [&](KeyCache& c, const std::vector<std::pair<uint64_t, Vec3>>& extra)
    {
        if (extra.empty()) return;
        const size_t before = c.size();
        for (const auto& e : extra) c.insert(e.first, e.second);
        c.finish();
        taken += c.size() - before;
    };
    merge(specCache_, m.speculative);
    merge(impactCache_, m.impact);
    merge(history_, m.history);
    handedOver_.assign(chains_.size(), 0);
    return taken;
}


bool ChainSystem::decodeContactKey
(
    uint64_t key, uint64_t& a, uint64_t& b, int& feature, int& shift
) const
{
    // (the indexed count while the index holds: nSegments() sums over the
    // chains, O(chains) a key)
    const uint64_t nSeg = uint64_t(indexedSegments());
    return decodeContactKey(key, nSeg, a, b, feature, shift);
}


bool ChainSystem::decodeContactKey
(
    uint64_t key, const uint64_t nSeg, uint64_t& a, uint64_t& b, int& feature,
    int& shift
) const
{
    const int np = int(periodic_.size());
    for (int code = -np; code <= np; ++code)
    {
        const uint64_t k = contactKey(0, 0, 0, code) ^ key;
        a = k >> 36;
        b = (k >> 4) & 0xFFFFFFFFULL;
        if (a < b && a < nSeg && b < nSeg + walls_.size())
        {
            feature = int(k & 15);
            shift = code;
            return true;
        }
    }
    return false;
}


int ChainSystem::addWall(const Wall& w)
{
    walls_.push_back(w);
    facesDirty_ = true;
    candValid_ = false;
    planes_.clear();
    for (size_t k = 0; k < walls_.size(); ++k)
    {
        if (walls_[k].kind() == Wall::Kind::plane) planes_.push_back(int(k));
    }
    return int(walls_.size()) - 1;
}


void ChainSystem::indexSegments()
{
    keptStructure_ = false;     // (the solver's chains and speed offsets)
    owner_.clear();
    segReach_.clear();
    segRadius_.clear();
    segChain_.clear();
    chainFirst_.clear();
    maxExtent_ = 0;
    minDiameter_ = std::numeric_limits<double>::max();
    maxDiameter_ = 0;
    minMass_ = std::numeric_limits<double>::max();
    dofsTotal_ = 0;
    for (size_t c = 0; c < chains_.size(); ++c)
    {
        dofsTotal_ += size_t(chains_[c].nDofs());
        chainFirst_.push_back(int(owner_.size()));
        for (int s = 0; s < chains_[c].nSegments(); ++s)
        {
            owner_.emplace_back(int(c), s);
            segChain_.push_back(uint32_t(c));
            const SegmentProperties& sp = chains_[c].segment(s);
            segReach_.push_back(0.5*sp.length + sp.radius());
            segRadius_.push_back(sp.radius());
            maxExtent_ = std::max(maxExtent_, sp.length + sp.diameter);
            minDiameter_ = std::min(minDiameter_, sp.diameter);
            maxDiameter_ = std::max(maxDiameter_, sp.diameter);
            minMass_ = std::min(minMass_, sp.mass());
        }
    }
    minRadius_ = minDiameter_/2;
    // wide enough that every pair closing within a step (speed times step
    // up to motionFraction diameters, both sides) is a candidate (the
    // detection gaps' bound); the search's margin at least that, wider
    // where findCandidates widened it
    baseMargin_ = std::max(2.0, 2*p_.motionFraction + 0.5)*maxDiameter_;
    const double cell = searchCell();
    if (cell != cellSize_) facesDirty_ = true;
    cellSize_ = cell;
    centres_.resize(owner_.size());
    refStart_.resize(owner_.size());
    refEnd_.resize(owner_.size());
    segWork_.assign(owner_.size(), 0.0);
    chainSpeed_.assign(chains_.size(), 0.0);
    chainGrow_.assign(chains_.size(), 0.0);
    nextGrow_.assign(chains_.size(), 0.0);
    reuseValid_ = false;
    chainD2_.assign(chains_.size(), 0.0);
    scanValid_ = false;
    candValid_ = false;             // the candidates name segments by index
}


// * * * * * * * * * * * * * * * Time step  * * * * * * * * * * * * * * * * //

double ChainSystem::fastestChain(int& chain, bool& finite) const
{
    double v = 0;
    chain = -1;
    finite = true;
    // the speeds the last sub-step's end scanned, if nothing has touched
    // the chains since (the same numbers: each is the chain's own
    // maxPointSpeed at its present state)
    const bool scanned = scanCurrent() && chainSpeed_.size() == chains_.size();
    for (size_t k = 0; k < chains_.size(); ++k)
    {
        const double vi = scanned ? chainSpeed_[k] : chains_[k].maxPointSpeed();
        if (!std::isfinite(vi))
        {
            if (finite) chain = int(k);
            finite = false;
        }
        else if (finite && (vi > v || chain < 0))
        {
            v = vi;
            chain = int(k);
        }
        else if (vi > v)
        {
            v = vi;
        }
    }
    return v;
}


Vec3 ChainSystem::wrap(Vec3 x) const
{
    for (const Periodic& q : periodic_)
    {
        const double L = q.hi - q.lo;
        x -= std::floor((q.n.dot(x) - q.lo)/L)*q.shift;
    }
    return x;
}


double ChainSystem::maxWallSpeed() const
{
    double v = 0;
    for (const Wall& w : walls_)
    {
        if (w.moves())
        {
            for (const Vec3& x : w.vertices()) v = std::max(v, w.velocityAt(x).norm());
        }
    }
    return v;
}


double ChainSystem::stableTimeStep()
{
    return stableTimeStepLimit().h;
}


ChainSystem::StepLimit ChainSystem::stableTimeStepLimit()
{
    update();
    StepLimit l;
    l.h = p_.maxStep;
    if (chains_.empty()) return l;
    auto limit = [&l](double h, StepLimit::Kind k, int chain)
    {
        if (h < l.h) { l.h = h; l.kind = k; l.chain = chain; }
    };
    int fastest;
    bool finite;
    const double vChains = fastestChain(fastest, finite);
    const double v = std::max(vChains, maxWallSpeed());
    // a chain whose state is not finite has no stable step: 0 stops the
    // run, naming it
    if (!finite) limit(0, StepLimit::Kind::motion, fastest);
    else if (v > 0)
    {
        limit(p_.motionFraction*minDiameter_/v, StepLimit::Kind::motion, (v > vChains) ? -1 : fastest);
    }
    double rate = 0;
    int stiffest = -1;
    for (size_t k = 0; k < chains_.size(); ++k)
    {
        const double r = chains_[k].springRate();
        if (r > rate) { rate = r; stiffest = int(k); }
    }
    if (rate > 0) limit(p_.springFraction/rate, StepLimit::Kind::jointSpring, stiffest);
    if (!model_->impulsive())
    {
        limit
        (
            p_.softFraction*std::min
            (
                model_->criticalTimeStep(minMass_/2, minRadius_/2),
                model_->criticalTimeStep(minMass_, minRadius_)
            ),
            StepLimit::Kind::contactStiffness, -1
        );
    }
    return l;
}


double ChainSystem::detectionGap(double h, double vMax) const
{
    const double g = p_.gravity.norm();
    const double gap = 2*vMax*h + g*h*h + 0.1*minDiameter_;
    return std::min(gap, baseMargin_);
}


// * * * * * * * * * * * * * * * * Detection  * * * * * * * * * * * * * * * //

double ChainSystem::displacement2(const Chain& ch, size_t& k) const
{
    // (of the segments' ends: a segment turning about its centre moves
    // them, and the search's box test, not its centre)
    double d2 = 0;
    for (int i = 0; i < ch.nSegments(); ++i, ++k)
    {
        d2 = std::max(d2, (ch.segmentStart(i) - refStart_[k]).squaredNorm());
        d2 = std::max(d2, (ch.segmentEnd(i) - refEnd_[k]).squaredNorm());
    }
    return d2;
}


double ChainSystem::centreDisplacement2() const
{
    double d2 = 0;
    size_t k = 0;
    for (const Chain& ch : chains_) d2 = std::max(d2, displacement2(ch, k));
    return d2;
}


void ChainSystem::changed(const std::vector<int>& ks)
{
    for (const int k : ks)
    {
        if (k < 0 || size_t(k) >= chains_.size())
        {
            throw std::out_of_range("ChainSystem::changed: no chain " + std::to_string(k));
        }
    }
    if (!scanCurrent())
    {
        scanValid_ = false;
        return;
    }
    for (const int k : ks) scanChain(size_t(k));
    if (!ks.empty()) changedSinceScan_ = true;
}


void ChainSystem::scanChain(size_t k)
{
    // chain k's fastest point and (candidates valid) its largest squared
    // centre displacement since the search, for the next sub-step
    const Chain& c = chains_[k];
    size_t first = size_t(chainFirst_[k]);
    chainSpeed_[k] = c.maxPointSpeed();
    chainD2_[k] = candValid_ ? displacement2(c, first) : 0.0;
}


double ChainSystem::scannedMax(double& d2) const
{
    double v = 0;
    d2 = 0;
    for (size_t k = 0; k < chainSpeed_.size(); ++k)
    {
        const double vi = chainSpeed_[k];
        if (std::isfinite(vi) && vi > v) v = vi;
        if (candValid_) d2 = std::max(d2, chainD2_[k]);
    }
    return v;
}


void ChainSystem::findCandidates(double maxGap, double d2)
{
    // a pair within maxGap now was within maxGap + 2 d + the walls' travel
    // at the search, d the largest displacement of a segment centre since
    // (d2 = d^2 when the caller has it, else negative)
    if (candValid_)
    {
        if (d2 < 0) d2 = centreDisplacement2();
        if (std::isfinite(d2) && maxGap + 2*std::sqrt(d2) + wallMoved_ <= candGap_) return;
    }
    // the search takes the grid's whole margin (cells of maxExtent_ plus
    // it): the larger gap lets more pairs through to the box test of the
    // narrow phase, and the list lasts until the segments have moved half
    // the margin left over
    candGap_ = std::max(maxGap, cellSize_ - maxExtent_);
    searchCandidates(candGap_);
    ++stats_.totalSearches;
    wallMoved_ = 0;
    candValid_ = true;
    // The margin for the next search. A search costs about as much per
    // segment as the narrow phase's tests of ten candidate pairs (the
    // dilute cloud: 300 against some 30 ns), and a list serves until its
    // segments have used up the margin: where the candidate pairs of two
    // chains per segment times the sub-steps the list served come below
    // 10 (a dilute cloud, where the search takes a quarter of the time),
    // the next search's margin is half as wide again, up to
    // searchMarginMax times the base, so that the list lasts longer for a
    // few more candidates; above 40 (a bed at rest, a drum) it narrows back
    // towards the base. The contacts are those of any search (the narrow
    // phase takes each pair within its own gap, which the base margin
    // bounds), so only the time changes
    const long served = stats_.totalSteps - lastSearch_ + 1;
    lastSearch_ = stats_.totalSteps;
    size_t between = 0;             // (a chain's own pairs aside: more for longer chains)
    for (const Candidate& c : candidates_) between += (segChain_[c.a] != segChain_[c.b]);
    const double load = double(between)/double(std::max<size_t>(owner_.size(), 1))*double(served);
    double factor = marginFactor_;
    if (load < 10) factor = std::min(p_.searchMarginMax, 1.5*factor);
    else if (load > 40) factor = std::max(1.0, factor/1.5);
    if (factor != marginFactor_)
    {
        marginFactor_ = factor;
        cellSize_ = searchCell();
        facesDirty_ = true;         // the faces' cells are the grid's
    }
}


void ChainSystem::searchCandidates(double maxGap)
{
    // the centres for the grid, the ends for the pairs' box test below
    const int nAxes = (p_.dim == Dimension::two) ? 2 : 3;
    {
        size_t k = 0;
        for (const Chain& ch : chains_)
        {
            for (int i = 0; i < ch.nSegments(); ++i, ++k)
            {
                centres_[k] = ch.centre(i);
                refStart_[k] = ch.segmentStart(i);
                refEnd_[k] = ch.segmentEnd(i);
            }
        }
    }
    // A pair whose boxes so grown do not overlap is no candidate: its
    // capsules are farther apart than maxGap along an axis, and the narrow
    // phase's box test (each box grown by the radius and half the pair's
    // gap, at most maxGap less twice the ends' displacement since: the
    // list's validity, findCandidates) would skip it until the next
    // search. The same contacts, from a list that in a bed of slender
    // segments is a quarter of their bounding spheres' pairs
    // (each box grown by the segment's radius and half the gap)
    auto apart = [&](const uint32_t a, const uint32_t b, const Vec3& S)
    {
        Vec3 la, ha, lb, hb;
        capsuleBox(refStart_[a], refEnd_[a], segRadius_[a] + 0.5*maxGap, la, ha);
        capsuleBox(refStart_[b], refEnd_[b], segRadius_[b] + 0.5*maxGap, lb, hb);
        return boxesApart(la, ha, lb + S, hb + S, nAxes);
    };
    // periodic images of the segments near a periodic plane
    images_.clear();
    const std::vector<Vec3>* items = &centres_;
    if (!periodic_.empty())
    {
        allCentres_ = centres_;
        for (size_t p = 0; p < periodic_.size(); ++p)
        {
            const Periodic& q = periodic_[p];
            for (size_t k = 0; k < centres_.size(); ++k)
            {
                const double x = q.n.dot(centres_[k]);
                if (x - q.lo < cellSize_)
                {
                    images_.push_back({uint32_t(k), int(p) + 1});
                    allCentres_.push_back(centres_[k] + q.shift);
                }
                if (q.hi - x < cellSize_)
                {
                    images_.push_back({uint32_t(k), -int(p) - 1});
                    allCentres_.push_back(centres_[k] - q.shift);
                }
            }
        }
        items = &allCentres_;
    }
    const uint32_t nReal = uint32_t(centres_.size());
    // each item's reach (half length + radius) and chain, images' those of
    // their segments
    const std::vector<double>* reach = &segReach_;
    const std::vector<uint32_t>* tag = &segChain_;
    if (!images_.empty())
    {
        itemReach_ = segReach_;
        itemTag_ = segChain_;
        for (const auto& im : images_)
        {
            itemReach_.push_back(segReach_[im.first]);
            itemTag_.push_back(segChain_[im.first]);
        }
        reach = &itemReach_;
        tag = &itemTag_;
    }
    grid_.build(*items, cellSize_, p_.dim, *reach, *tag);

    bool moving = false;
    for (const Wall& w : walls_) moving = moving || w.moves();
    if (facesDirty_ || moving)
    {
        std::vector<Vec3> lo, hi;
        std::vector<int> faceIds;
        faceLo_.resize(walls_.size());
        faceHi_.resize(walls_.size());
        for (size_t k = 0; k < walls_.size(); ++k)
        {
            if (walls_[k].kind() != Wall::Kind::face) continue;
            Vec3 a, b;
            walls_[k].bounds(a, b);
            faceLo_[k] = a;
            faceHi_[k] = b;
            lo.push_back(a);
            hi.push_back(b);
        }
        grid_.buildFaces(lo, hi);
        facesDirty_ = false;
    }

    // pairs within reach (the broad phase tests the distance from its own
    // cell-ordered copy of the centres); segment ids are consecutive along
    // a chain, so two of one chain are neighbours when j = i + 1
    candidates_.clear();
    const bool self = p_.selfContact;
    grid_.forEachNear
    (
        maxGap,
        [&](uint32_t i, uint32_t j, uint32_t ti, uint32_t tj)
        {
            if (i < nReal && j < nReal)
            {
                if (ti == tj && (!self || j - i <= 1)) return;
                if (exchange_ && !resolvesHere(int(ti), int(tj))) return;
                if (apart(i, j, Vec3::Zero())) return;
                candidates_.push_back({i, j, 0});
                return;
            }
            // an image pair: segment a real, b (a segment's image) shifted
            int code = 0;
            uint32_t a = i, b = j;
            if (i >= nReal && j >= nReal) return;
            if (i >= nReal) std::swap(a, b);
            // segment a against the image of segment k: the same physical
            // pair as k against a's image (shift negated), which is listed
            // too only when a has an image: keep both orientations in one
            // canonical form, duplicates go below
            const auto& im = images_[b - nReal];
            code = im.second;
            b = im.first;
            if (b < a) { std::swap(a, b); code = -code; }
            if (segChain_[a] == segChain_[b]) return;
            if (exchange_ && !resolvesHere(int(segChain_[a]), int(segChain_[b]))) return;
            if (apart(a, b, shiftOf(code))) return;
            candidates_.push_back({a, b, code});
        }
    );

    // in the order of their segments, not of the grid's cells: the soft
    // models' forces are summed in the candidates' order, which then does
    // not depend on where the segments lie, nor on when the list was
    // searched. By a counting sort on the first segment, then each
    // segment's few candidates by insertion (O(n): a comparison sort of
    // the list was 4 % of a rotary drum's run, its list searched again
    // every sub-step). The impulse model's contacts are ordered by the
    // narrow phase (by height, then key: a total order, whatever the
    // candidates'), so they are left in the grid's order (the sort was a
    // fifth of the search in the drum), but for the periodic images' pairs,
    // whose duplicates the sort brings together
    if (!model_->impulsive() || !images_.empty())
    {
        bucketSort
        (
            candidates_, candScratch_, size_t(nReal),
            [](const Candidate& c) { return size_t(c.a); },
            [](const Candidate& x, const Candidate& y)
            {
                return std::tie(x.b, x.shift) < std::tie(y.b, y.shift);
            },
            radixCount_
        );
        candidates_.swap(candScratch_);
    }
    if (!images_.empty())
    {
        // a pair across a periodic plane can be found from both sides
        candidates_.erase
        (
            std::unique
            (
                candidates_.begin(), candidates_.end(),
                [](const Candidate& x, const Candidate& y)
                {
                    return x.a == y.a && x.b == y.b && x.shift == y.shift;
                }
            ),
            candidates_.end()
        );
    }

    // faces are numbered among walls of kind face, in wall order
    std::vector<int> faceWall;
    for (size_t k = 0; k < walls_.size(); ++k)
    {
        if (walls_[k].kind() == Wall::Kind::face) faceWall.push_back(int(k));
    }
    wallCandidates_.clear();
    const size_t nItems = items->size();
    for (size_t m = 0; m < nItems; ++m)
    {
        const uint32_t k = m < nReal ? uint32_t(m) : images_[m - nReal].first;
        if (exchange_ && !resolvesHere(int(segChain_[k]), -1)) continue;
        const int code = m < nReal ? 0 : images_[m - nReal].second;
        const Vec3& x = (*items)[m];
        grid_.forEachFace
        (
            x,
            [&](uint32_t f) { wallCandidates_.push_back({k, uint32_t(faceWall[f]), code}); }
        );
        const double reach = segReach_[k] + maxGap;
        // a plane along a periodic direction meets a segment's image where
        // it meets the segment: the image's contact would be the same one
        // again (twice the support, twice a soft model's force)
        const Vec3 S = shiftOf(code);
        for (int w : planes_)
        {
            const Wall& W = walls_[w];
            if (code != 0 && std::abs(W.normal().dot(S)) <= 1e-12*S.norm()) continue;
            if (W.normal().dot(x - W.vertices()[0]) <= reach)
            {
                wallCandidates_.push_back({k, uint32_t(w), code});
            }
        }
    }
}


void ChainSystem::narrowPhase
(
    double maxGap, std::vector<Contact>& out, const double* grow, double wallHalf
) const
{
    narrowPhaseUnsorted(maxGap, out, grow, wallHalf);
    // Contacts ordered by height against gravity: the solver sweeps them
    // up and down in memory order, and support propagates through a stack.
    // The heights in bands of half the thinnest diameter, and within a
    // band along a horizontal axis: a layer of a bed is swept from one
    // side to the other, its contacts' chains next to each other (in a
    // layer ordered by exact heights, which differ by round-off, the
    // sweep jumped across the whole bed from one contact to the next).
    // Bands and the axis are fixed in space, the same on every processor.
    // Places along the axis in steps of a thousandth of the thinnest
    // diameter, a step's contacts in the order of their keys: contacts at
    // one point (a joint's two segments on the segment below it) are then
    // taken in the same order every step, not in the order round-off gives
    // their places, which swapped an eighth of a bed's contacts from one
    // step to the next
    const Vec3 up = p_.gravity.norm() > 0 ? Vec3(-p_.gravity.normalized()) : Vec3::UnitY();
    const Vec3 across =
        (std::abs(up.x()) < 0.9 ? Vec3(Vec3::UnitX() - up.x()*up) : Vec3(Vec3::UnitZ() - up.z()*up)).normalized();
    const double band = 0.5*minDiameter_;
    const double place = 1e-3*minDiameter_;
    // by radix sorts of the positions' bits, taken to an unsigned order
    // (O(n): a comparison sort was a tenth of a dense impulse step at
    // 1,000 chains, and grew with log n)
    const size_t n = out.size();
    auto& h = heightScratch_;
    auto& t = heightScratch2_;
    // (the last call's order, if it had as many contacts: tried first below)
    const bool hadOrder = (h.size() == n);
    h.resize(n);
    t.resize(n);
    auto ordered = [](double x)
    {
        x += 0.0;                                       // -0 is +0
        uint64_t b;
        std::memcpy(&b, &x, sizeof b);
        return (b >> 63) ? ~b : (b | (uint64_t(1) << 63));
    };
    // stable passes of 11 bits, the least significant first; a digit the
    // same for all (the exponent's in a bed, most of a band's) is found by
    // one pass over the keys and skipped without counting
    std::vector<size_t>& count = radixCount_;
    auto radix = [&]()
    {
        if (n == 0) return;
        constexpr uint64_t mask = 0x7FF;
        uint64_t differ = 0;
        for (const auto& e : h) differ |= e.first ^ h[0].first;
        for (int shift = 0; shift < 64; shift += 11)
        {
            if (((differ >> shift) & mask) == 0) continue;
            count.assign(mask + 2, 0);
            for (const auto& e : h) ++count[((e.first >> shift) & mask) + 1];
            for (size_t d = 1; d <= mask + 1; ++d) count[d] += count[d - 1];
            for (const auto& e : h) t[count[(e.first >> shift) & mask]++] = e;
            h.swap(t);
        }
    };
    // along the axis, then (stable) by band: bands, each along the axis
    // (each contact's place, band and key taken in one pass in order: the
    // sorts then read 8-byte arrays, not the contacts out of order, which
    // at a million contacts missed the cache at every read)
    auto& along = alongScratch_;
    auto& bandOf = bandScratch_;
    auto& keyOf = keyOfScratch_;
    along.resize(n);
    bandOf.resize(n);
    keyOf.resize(n);
    for (size_t k = 0; k < n; ++k)
    {
        const Contact& c = out[k];
        const Vec3& pA = points_[c.geo].pA;
        along[k] = ordered(std::floor(pA.dot(across)/place));
        bandOf[k] = ordered(std::floor(pA.dot(up)/band));
        keyOf[k] = c.key;
    }
    // The last call's order, taken to these contacts' band, place and key
    // by insertion: in a bed at rest the contacts and their order stay from
    // step to step but for a few neighbours whose places differ by
    // round-off, and the sorts below are skipped. When the triples are
    // distinct their order is unique, the one the sorts give; given up
    // (and sorted) when two are equal, or the order was far from them
    if (hadOrder && n > 0)
    {
        auto before = [&](const uint32_t a, const uint32_t b)
        {
            if (bandOf[a] != bandOf[b]) return bandOf[a] < bandOf[b];
            if (along[a] != along[b]) return along[a] < along[b];
            return keyOf[a] < keyOf[b];
        };
        size_t moves = 0;
        const size_t maxMoves = n;
        bool strict = true;
        for (size_t i = 1; i < n && strict; ++i)
        {
            const auto v = h[i];
            size_t j = i;
            for (; j > 0 && before(v.second, h[j - 1].second); --j)
            {
                h[j] = h[j - 1];
                if (++moves > maxMoves) break;
            }
            h[j] = v;
            strict = moves <= maxMoves && (j == 0 || before(h[j - 1].second, v.second));
        }
        if (strict)
        {
            gatherSorted(out, h);
            return;
        }
    }
    for (size_t k = 0; k < n; ++k) h[k] = {along[k], uint32_t(k)};
    radix();
    for (auto& e : h) e.first = bandOf[e.second];
    radix();
    // the same band and place (a symmetric pile) in the order of their
    // keys, not of the broad phase's cells, which depend on all the
    // chains: a cluster is then resolved alike whatever else the system
    // holds
    auto same = [&](const std::pair<uint64_t, uint32_t>& a, const std::pair<uint64_t, uint32_t>& b)
    {
        return a.first == b.first && along[a.second] == along[b.second];
    };
    for (size_t i = 0; i < n;)
    {
        size_t j = i + 1;
        while (j < n && same(h[j], h[i])) ++j;
        if (j - i > 1)
        {
            std::sort
            (
                h.begin() + i, h.begin() + j,
                [&](const std::pair<uint64_t, uint32_t>& a, const std::pair<uint64_t, uint32_t>& b)
                {
                    return keyOf[a.second] < keyOf[b.second];
                }
            );
        }
        i = j;
    }
    gatherSorted(out, h);
}


void ChainSystem::gatherSorted
(
    std::vector<Contact>& out, const std::vector<std::pair<uint64_t, uint32_t>>& order
) const
{
    // the contacts gathered in that order, each fetched a few ahead (the
    // reads out of order are then overlapped, not waited for one by one)
    const size_t n = out.size();
    auto& sorted = sortScratch_;
    sorted.clear();
    sorted.reserve(n);
    constexpr size_t ahead = 8;
    for (size_t i = 0; i < n; ++i)
    {
        if (i + ahead < n) prefetchContact(&out[order[i + ahead].second]);
        sorted.push_back(out[order[i].second]);
    }
    out.swap(sorted);
}


template<class Visit>
void ChainSystem::forEachContact
(
    double maxGap, Visit&& visit, bool endsTaken, const double* grow, double wallHalf
) const
{
    // half a pair's gap on each segment (and on a wall): the same, or
    // each segment's own (half + half = maxGap exactly without grow)
    auto half = [&](size_t k) { return grow ? grow[k] : 0.5*maxGap; };
    const double wallHalfGap = grow ? wallHalf : 0.5*maxGap;
    const uint64_t nSeg = owner_.size();

    // Each segment's capsule box grown by half the gap on every side: two
    // capsules within maxGap have overlapping boxes, so a pair whose boxes
    // do not overlap is skipped before the exact closest points (most of
    // the broad phase's neighbours in a loose lattice or a bed)
    // (all segments' ends and boxes first, in the order of the segments,
    // when segments have a candidate each or more, as in a bed: the pairs
    // then read them from one array, not from their chains; else each
    // candidate's two, as in a dilute cloud)
    auto ends = [&](size_t k, Vec3& a, Vec3& b, double& r)
    {
        if (endsTaken)
        {
            a = segEnds_[k].a; b = segEnds_[k].b; r = segEnds_[k].r;
            return;
        }
        const Chain& C = chains_[owner_[k].first];
        const int i = owner_[k].second;
        a = C.segmentStart(i);
        b = C.segmentEnd(i);
        r = C.segment(i).radius();
    };
    auto box = [&](const SegmentEnds& g, const double halfGap, Vec3& l, Vec3& u)
    {
        capsuleBox(g.a, g.b, g.r + halfGap, l, u);
    };
    auto& lo = boxLo_;
    auto& hi = boxHi_;
    auto& geo = segEnds_;
    const bool allBoxes =
        candidates_.size() + wallCandidates_.size() >= owner_.size();
    if (allBoxes)
    {
        lo.resize(nSeg);
        hi.resize(nSeg);
        if (!endsTaken) geo.resize(nSeg);
        for (size_t k = 0; k < nSeg; ++k)
        {
            if (!endsTaken) ends(k, geo[k].a, geo[k].b, geo[k].r);
            box(geo[k], half(k), lo[k], hi[k]);
        }
    }
    // face boxes: kept from the broad phase, moving faces' taken now
    for (size_t k = 0; k < walls_.size() && k < faceLo_.size(); ++k)
    {
        if (walls_[k].kind() == Wall::Kind::face && walls_[k].moves())
        {
            walls_[k].bounds(faceLo_[k], faceHi_[k]);
        }
    }
    const int nAxes = (p_.dim == Dimension::two) ? 2 : 3;
    auto apart = [&](const Vec3& loA, const Vec3& hiA, const Vec3& loB, const Vec3& hiB)
    {
        return boxesApart(loA, hiA, loB, hiB, nAxes);
    };

    GeometricContact gc[2];
    PointContact pc;
    SegmentEnds ga, gb;
    for (const Candidate& cd : candidates_)
    {
        const Vec3 S = shiftOf(cd.shift);
        if (allBoxes)
        {
            if (apart(lo[cd.a], hi[cd.a], lo[cd.b] + S, hi[cd.b] + S)) continue;
        }
        else
        {
            ends(cd.a, ga.a, ga.b, ga.r);
            ends(cd.b, gb.a, gb.b, gb.r);
            Vec3 la, ha, lb, hb;
            box(ga, half(cd.a), la, ha);
            box(gb, half(cd.b), lb, hb);
            if (apart(la, ha, lb + S, hb + S)) continue;
        }
        const SegmentEnds& A = allBoxes ? geo[cd.a] : ga;
        const SegmentEnds& B = allBoxes ? geo[cd.b] : gb;
        const int n = segmentPairContacts
        (
            A.a, A.b, A.r, B.a + S, B.b + S, B.r, half(cd.a) + half(cd.b), p_.dim, gc, true
        );
        for (int k = 0; k < n; ++k)
        {
            pc.a = cd.a;
            pc.b = cd.b;
            pc.wall = false;
            pc.feature = gc[k].feature;
            pc.key = contactKey(cd.a, cd.b, pc.feature, cd.shift);
            pc.n = gc[k].normal;
            // both bodies take the impulse at one point, the middle of the
            // gap, so that friction conserves angular momentum exactly
            // (on B: the same point of its periodic image, taken back)
            pc.pA = 0.5*((gc[k].pA - A.r*pc.n) + (gc[k].pB + B.r*pc.n));
            pc.pB = pc.pA - S;
            pc.gap = gc[k].gap;
            pc.weight = 1.0/n;
            visit(pc);
        }
    }
    for (const WallCandidate& wc : wallCandidates_)
    {
        const Vec3 S = shiftOf(wc.shift);
        const Wall& W = walls_[wc.wall];
        if (!allBoxes) ends(wc.seg, ga.a, ga.b, ga.r);
        const SegmentEnds& A = allBoxes ? geo[wc.seg] : ga;
        if (W.kind() == Wall::Kind::face)
        {
            // the face's box against the capsule's, grown by the whole gap
            const Vec3 g = Vec3::Constant(wallHalfGap);
            Vec3 la, ha;
            if (allBoxes) { la = lo[wc.seg]; ha = hi[wc.seg]; }
            else box(A, half(wc.seg), la, ha);
            if (apart(la + S - g, ha + S + g, faceLo_[wc.wall], faceHi_[wc.wall]))
            {
                continue;
            }
        }
        const int n = W.contacts
        (
            A.a + S, A.b + S, A.r, half(wc.seg) + wallHalfGap, p_.dim,
            owner_[wc.seg].second == 0, gc
        );
        for (int k = 0; k < n; ++k)
        {
            pc.a = wc.seg;
            pc.b = wc.wall;
            pc.wall = true;
            pc.feature = gc[k].feature;
            pc.key = contactKey(wc.seg, nSeg + wc.wall, pc.feature, wc.shift);
            pc.n = gc[k].normal;
            // on the segment: its image's point, taken back
            pc.pA = gc[k].pA - A.r*pc.n - S;
            pc.pB = gc[k].pB;
            pc.gap = gc[k].gap;
            pc.weight = 1.0/n;
            visit(pc);
        }
    }
}


void ChainSystem::narrowPhaseUnsorted
(
    double maxGap, std::vector<Contact>& out, const double* grow, double wallHalf
) const
{
    out.clear();
    points_.clear();
    forEachContact
    (
        maxGap,
        [&](const PointContact& pc)
        {
            Contact& c = out.emplace_back();
            c.geo = uint32_t(points_.size());
            points_.push_back({pc.pA, pc.pB, pc.n});
            const auto& oa = owner_[pc.a];
            c.ca = oa.first; c.sa = oa.second;
            if (pc.wall)
            {
                c.cb = -1; c.sb = int(pc.b);
            }
            else
            {
                const auto& ob = owner_[pc.b];
                c.cb = ob.first; c.sb = ob.second;
            }
            c.key = pc.key;
            c.gap = pc.gap;
        },
        false, grow, wallHalf
    );
}


// * * * * * * * * * * * * * * * Impulse solver  * * * * * * * * * * * * * * //

namespace
{

// f(std::integral_constant<int, n>()) for the chains' usual speed lengths
// (2D fibres of 2, 3 or 4 segments, 3D of 3: loops fixed at compile time),
// f(std::integral_constant<int, -1>()) for any other
template<class F>
inline void withDofs(const int n, F&& f)
{
    switch (n)
    {
        case 4: f(std::integral_constant<int, 4>()); break;
        case 5: f(std::integral_constant<int, 5>()); break;
        case 6: f(std::integral_constant<int, 6>()); break;
        case 12: f(std::integral_constant<int, 12>()); break;
        default: f(std::integral_constant<int, -1>()); break;
    }
}


// A contact's rows for one of its chains (buildRows): J = (R^T G) rows
// 0..NR-1 (NR x n, column major), K = M^-1 J^T (n x NR), W += J K; plain
// loops into the arena, the chain's speed length n fixed at compile time
// when N > 0
// (Gm null: J is filled already, Chain::planeContactRows)
template<int NR, int N>
inline void fillContactRows
(
    const Eigen::Matrix<double, 3, 3>& Rt,
    const Mat3X* Gm,
    const double* Mi,
    double* J,
    double* K,
    Mat3& W,
    const int nRun
)
{
    const int n = (N > 0) ? N : nRun;
    if (Gm)
    {
        for (int j = 0; j < n; ++j)
        {
            for (int k = 0; k < NR; ++k)
            {
                J[k + NR*j] = Rt(k, 0)*(*Gm)(0, j) + Rt(k, 1)*(*Gm)(1, j) + Rt(k, 2)*(*Gm)(2, j);
            }
        }
    }
    for (int k = 0; k < NR; ++k)
    {
        for (int j = 0; j < n; ++j)
        {
            double sum = 0;
            for (int m = 0; m < n; ++m) sum += Mi[j + n*m]*J[k + NR*m];
            K[j + n*k] = sum;
        }
    }
    for (int a = 0; a < NR; ++a)
    {
        for (int b = 0; b < NR; ++b)
        {
            double sum = 0;
            for (int j = 0; j < n; ++j) sum += J[a + NR*j]*K[j + n*b];
            W(a, b) += sum;
        }
    }
}

} // End namespace


void ChainSystem::buildRows(std::vector<Contact>& cs)
{
    keptRows_ = false;          // (the kept rows' arena is rewritten)
    const bool two = (p_.dim == Dimension::two);
    const int nr = two ? 2 : 3;

    // each contact's rows in the arena after the last one's, its chains'
    // speed lengths taken as its rows are built (in the same pass: a pass
    // of its own over a million contacts, each chain's length read out of
    // cache, was a tenth of the rows' time); the arena grows by a quarter
    // at least, and is never shrunk, so that it is not zeroed again every
    // step
    size_t total = 0;
    wallBehindFace_ = false;
    Mat3X G, GB;
    for (size_t k = 0; k < cs.size(); ++k)
    {
        // (the points of a contact a few ahead asked for: the contacts
        // are in height order, their points in the narrow phase's)
        if (k + 6 < cs.size()) prefetchContact(&points_[cs[k + 6].geo]);
        Contact& c = cs[k];
        const Chain& A = chains_[c.ca];
        c.nA = A.nDofs();
        c.nB = (c.cb >= 0 && c.cb != c.ca) ? chains_[c.cb].nDofs() : 0;
        c.off = total;
        total += size_t(rowsLength(nr, c.nA, c.nB));
        if (total > arena_.size()) arena_.resize(std::max(total, arena_.size() + arena_.size()/4));
        // (the solver's rows hold 16-bit speed lengths)
        if (c.nA > 32767 || c.nB > 32767)
        {
            throw std::length_error("ChainSystem: a chain in contact has more than 32767 speeds");
        }
        // (a wall contact behind its face: the list taken again is checked
        // for those a search would not find, wallKept)
        if (c.cb < 0 && c.gap < -A.segment(c.sa).radius()) wallBehindFace_ = true;
        ContactPoints& P = points_[c.geo];
        // local frame n, t1, t2
        Vec3 t1, t2;
        if (two)
        {
            P.n.z() = 0;
            P.n.normalize();
            t1 = Vec3(-P.n.y(), P.n.x(), 0);
            t2 = Vec3::UnitZ();
        }
        else
        {
            const Vec3 ref = std::abs(P.n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
            t1 = P.n.cross(ref).normalized();
            t2 = P.n.cross(t1);
        }
        Eigen::Matrix<double, 3, 3> Rt;
        Rt.row(0) = P.n.transpose();
        Rt.row(1) = t1.transpose();
        Rt.row(2) = t2.transpose();

        // J = (R^T G) rows 0..nr-1, K = M^-1 J^T, W = J K: plain loops into
        // the arena, no temporaries
        Mat3 W = Mat3::Zero();
        // (Gm null: J in the arena already)
        auto fill = [&](const Chain& C, const Mat3X* Gm, size_t offJ, size_t offK, int n)
        {
            double* J = arena_.data() + offJ;
            double* K = arena_.data() + offK;
            const double* Mi = C.inverseMass().data();
            auto rows = [&](auto nr, auto nDofs)
            {
                fillContactRows<decltype(nr)::value, decltype(nDofs)::value>(Rt, Gm, Mi, J, K, W, n);
            };
            auto sized = [&](auto nr)
            {
                withDofs(n, [&](auto nDofs) { rows(nr, nDofs); });
            };
            if (two) sized(std::integral_constant<int, 2>());
            else sized(std::integral_constant<int, 3>());
        };

        // a plane chain's rows straight from its levers (the same
        // numbers as through the point Jacobian G); a chain's contact
        // with itself through G_a - G_b
        if (c.cb != c.ca && two && A.planeContactRows(c.sa, P.pA, P.n, arena_.data() + c.off))
        {
            fill(A, nullptr, c.off, offKA(c, nr), c.nA);
        }
        else
        {
            A.pointJacobian(c.sa, P.pA, G);
            if (c.cb == c.ca)
            {
                A.pointJacobian(c.sb, P.pB, GB);
                G -= GB;
            }
            fill(A, &G, c.off, offKA(c, nr), c.nA);
        }

        double* vWall = arena_.data() + offVWall(c, nr);
        for (int a = 0; a < nr; ++a) vWall[a] = 0;
        if (c.nB > 0)
        {
            const Chain& B = chains_[c.cb];
            if (two && B.planeContactRows(c.sb, P.pB, P.n, arena_.data() + offJB(c, nr)))
            {
                fill(B, nullptr, offJB(c, nr), offKB(c, nr), c.nB);
            }
            else
            {
                B.pointJacobian(c.sb, P.pB, GB);
                fill(B, &GB, offJB(c, nr), offKB(c, nr), c.nB);
            }
        }
        else if (c.cb < 0)
        {
            const Vec3 v = Rt*walls_[c.sb].velocityAt(P.pB);
            for (int a = 0; a < nr; ++a) vWall[a] = v(a);
        }
        double* Wc = arena_.data() + offW(c, nr);
        for (int b = 0; b < nr; ++b)
        {
            for (int a = 0; a < nr; ++a) Wc[a + nr*b] = W(a, b);
        }
        c.lambda.setZero();
        // (while the rows and the chains are in cache)
        c.vn0 = normalVelocity(c);
    }
    checkRowPlaces(total);
    arenaUsed_ = total;
}


void ChainSystem::checkRowPlaces(const size_t n)
{
    if (n > size_t(std::numeric_limits<uint32_t>::max()))
    {
        throw std::length_error("ChainSystem: the contacts' rows exceed 2^32 numbers");
    }
}


namespace
{

// u_A += K_A d and u_B -= K_B d for a contact's rows K (n x nr, column
// major; nB 0: no chain b), each component of d that is not 0 in turn:
// an impulse d on a contact (applyImpulse) and the warm starts on the
// solver's gathered speeds
inline void addImpulse
(
    const int nr, const double* d,
    const double* KA, double* uA, const int nA,
    const double* KB, double* uB, const int nB
)
{
    for (int k = 0; k < nr; ++k)
    {
        const double dk = d[k];
        if (dk == 0) continue;
        for (int j = 0; j < nA; ++j) uA[j] += KA[j + nA*k]*dk;
        for (int j = 0; j < nB; ++j) uB[j] -= KB[j + nB*k]*dk;
    }
}

} // End namespace


// The two functions below are the solver's inner loop: plain loops over
// the arena (column-major J: nr x n, K: n x nr), no temporaries
double ChainSystem::normalVelocity(const Contact& c) const
{
    // J_A u_A - J_B u_B - v_wall, the normal row alone
    const int nr = nRows();
    double v = 0;
    {
        const double* J = arena_.data() + c.off;
        const double* u = chains_[c.ca].speeds().data();
        for (int j = 0; j < c.nA; ++j) v += J[nr*j]*u[j];
    }
    if (c.nB > 0)
    {
        const double* J = arena_.data() + offJB(c, nr);
        const double* u = chains_[c.cb].speeds().data();
        for (int j = 0; j < c.nB; ++j) v -= J[nr*j]*u[j];
    }
    return v - arena_.data()[offVWall(c, nr)];
}


void ChainSystem::applyImpulse(const Contact& c, const Vec3& d)
{
    const int nr = nRows();
    addImpulse
    (
        nr, d.data(),
        arena_.data() + offKA(c, nr), chains_[c.ca].speedsRef().data(), c.nA,
        arena_.data() + offKB(c, nr), c.nB > 0 ? chains_[c.cb].speedsRef().data() : nullptr, c.nB
    );
}


int ChainSystem::solve(std::vector<Contact>& cs, bool friction, bool warmed, Rows rowsMode)
{
    if (warmed && memoryFound_.size() != cs.size())
    {
        throw std::logic_error("ChainSystem::solve: warmed contacts not the ones warmStart took");
    }
    return (p_.dim == Dimension::two)
        ? solveT<2>(cs, friction, warmed, rowsMode) : solveT<3>(cs, friction, warmed, rowsMode);
}


namespace
{

// The tangential impulse (l[1], and l[NR - 1] in 3D) onto the friction
// cone of radius cap: clipped in 2D, scaled back to the circle in 3D (the
// sweeps' projection and nncg's)
template<int NR>
inline void projectOnFrictionCone(double* l, const double cap)
{
    if (NR == 2)
    {
        l[1] = std::max(-cap, std::min(cap, l[1]));
    }
    else
    {
        const double t = std::sqrt(l[1]*l[1] + l[NR - 1]*l[NR - 1]);
        if (t > cap)
        {
            const double f = (t > 0) ? cap/t : 0.0;
            l[1] *= f;
            l[NR - 1] *= f;
        }
    }
}

// One projected Gauss-Seidel update of a contact row (solveT): the
// relative velocity from the chains' speeds, the normal impulse projected
// on [lo, inf), the tangential one on the friction cone, the change applied
// to the speeds; returns the largest velocity change. NA, NB: the chains'
// speed lengths when fixed at compile time (-1: the row's)
// (arena: the rows' arena, u: the gathered speeds; wallsStill: the wall's
// velocity taken as 0)
template<int NR, int NA, int NB, class Row>
inline double relaxRow
(
    Row& r, const double* arena, double* u, const bool wallsStill, const double mu,
    double* step = nullptr
)
{
    const int nA = (NA >= 0) ? NA : r.nA;
    const int nB = (NB >= 0) ? NB : r.nB;
    // (the rows' offsets fixed at compile time with the lengths)
    const double* JA = arena + r.off;
    const double* KA = JA + NR*nA;
    const double* JB = KA + NR*nA;
    const double* KB = JB + NR*nB;
    const double* W = KB + NR*nB;
    static constexpr double still[NR] = {};
    const double* vW = wallsStill ? still : W + NR*NR;
    double* uA = u + r.uA;
    double* uB = u + r.uB;
    double v[NR];
    for (int k = 0; k < NR; ++k) v[k] = -vW[k];
    for (int j = 0; j < nA; ++j)
        for (int k = 0; k < NR; ++k) v[k] += JA[k + NR*j]*uA[j];
    for (int j = 0; j < nB; ++j)
        for (int k = 0; k < NR; ++k) v[k] -= JB[k + NR*j]*uB[j];

    double d[NR], l[NR];
    l[0] = std::max(r.lo, r.lambda[0] - (v[0] - r.target)*r.invWn);
    d[0] = l[0] - r.lambda[0];
    const double cap = mu*l[0];
    if (NR == 2)
    {
        const double vt = v[1] + W[1]*d[0];
        l[1] = (cap > 0) ? r.lambda[1] - vt*r.iT[0] : 0.0;
    }
    else
    {
        const double vt1 = v[1] + W[1]*d[0];
        const double vt2 = v[NR - 1] + W[NR - 1]*d[0];
        l[1] = 0;
        l[NR - 1] = 0;
        if (cap > 0)
        {
            l[1] = r.lambda[1] - (r.iT[0]*vt1 + r.iT[1]*vt2);
            l[NR - 1] = r.lambda[NR - 1] - (r.iT[2]*vt1 + r.iT[3]*vt2);
        }
    }
    projectOnFrictionCone<NR>(l, cap);
    for (int k = 1; k < NR; ++k) d[k] = l[k] - r.lambda[k];
    bool any = false;
    for (int k = 0; k < NR; ++k) { any = any || d[k] != 0; r.lambda[k] += d[k]; }
    if (step)
    {
        for (int k = 0; k < NR; ++k) step[k] = d[k];
    }
    if (!any) return 0;

    for (int k = 0; k < NR; ++k)
    {
        if (d[k] == 0) continue;
        for (int j = 0; j < nA; ++j) uA[j] += KA[j + nA*k]*d[k];
        for (int j = 0; j < nB; ++j) uB[j] -= KB[j + nB*k]*d[k];
    }
    double maxdv = 0;
    for (int a = 0; a < NR; ++a)
    {
        double dv = 0;
        for (int b = 0; b < NR; ++b) dv += W[a + NR*b]*d[b];
        maxdv = std::max(maxdv, std::abs(dv));
    }
    return maxdv;
}

} // End namespace


template<int NR>
int ChainSystem::solveT(std::vector<Contact>& cs, bool friction, const bool warmed, const Rows rowsMode)
{
    // Projected Gauss-Seidel on the contact impulses. Sweeps alternate
    // direction (symmetric Gauss-Seidel) over the contacts, which
    // narrowPhase ordered by height against gravity: support propagates up
    // and load down a stack in one pair of sweeps. For speed the chains'
    // speeds are gathered into one flat array and each contact's hot data
    // into a compact row; both are scattered back at the end.
    const size_t nc = cs.size();
    if (nc == 0 && !exchange_) return 0;
    if (exchange_ && !baseTaken_)
    {
        throw std::logic_error("ChainSystem::solve: an exchange needs beginShared() first");
    }
    const double mu = friction ? p_.contact.friction : 0.0;
    // Rows::kept: the rows, islands and order that the last solve kept
    // (Rows::keep) for these very contacts, at the same configuration
    // (sameAsKept): only the speeds, the impulses, bounds and targets are
    // taken again
    const bool kept = (rowsMode == Rows::kept);
    if (kept && !(keptRows_ && !exchange_ && keptKeys_.size() == nc))
    {
        throw std::logic_error("ChainSystem::solve: no rows kept for these contacts");
    }
    keptRows_ = false;
    // (a solve without friction is the split impulse's, of pseudo-speeds
    // that move the chains apart: the walls held still)
    const bool wallsStill = !friction;
    using Row = SolverRow<NR>;
    std::vector<Row>& rows = solverRows<NR>();
    std::vector<int>& parent = islandOf_;
    auto find = [&](int a)
    {
        while (parent[a] != a) { parent[a] = parent[parent[a]]; a = parent[a]; }
        return a;
    };
    // an impulse d on a row's chains, as applyImpulse would but on the
    // gathered speeds (the arena and the speeds as they are now)
    auto impulse = [&](const Row& r, const double* d)
    {
        const double* J = arena_.data() + r.off;
        double* u = flat_.data();
        addImpulse(NR, d, J + r.kA(), u + r.uA, r.nA, J + r.kB(), u + r.uB, r.nB);
    };
    // a row's impulse, bound and target from its contact, and its warm
    // start (both ways of taking the rows)
    auto takeImpulses = [&](const size_t k, Row& r)
    {
        const Contact& c = cs[k];
        for (int a = 0; a < NR; ++a) r.lambda[a] = c.lambda(a);
        r.lo = c.lo; r.target = c.target;
        if (warmed && memoryFound_[k]) impulse(r, r.lambda);
    };
    // Ask for the cache lines of a row's rows in the arena, a few rows
    // ahead in a pass: the sweeps' order (by island, forwards and
    // backwards) is not one the hardware follows by itself, and a bed's
    // sweeps over 100,000 chains took an eighth longer without
    constexpr size_t ahead = 6;
    auto prefetchRows = [&](const Row& r)
    {
        prefetchBytes(arena_.data() + r.off, sizeof(double)*size_t(r.size()));
    };
    // 1/W_nn and the inverse of the tangential block
    auto invert = [&](Row& r)
    {
        const double* W = arena_.data() + r.off + r.w();
        r.invWn = 1/W[0];
        if constexpr (NR == 2)
        {
            r.iT[0] = 1/W[1 + NR];
        }
        else
        {
            const double a = W[1 + NR], b = W[1 + NR*(NR - 1)];
            const double e = W[NR - 1 + NR], f = W[NR - 1 + NR*(NR - 1)];
            const double idet = 1/(a*f - b*e);
            r.iT[0] = f*idet; r.iT[1] = -b*idet; r.iT[2] = -e*idet; r.iT[3] = a*idet;
        }
    };
    // Rows::kept, or the very contacts whose chains, islands and order the
    // solver holds from the last solve that kept them (the end of the last
    // sub-step's, for a bed at rest), their rows built anew since (the
    // same keys: the same segments, chains and speed lengths, so the same
    // chains taken in the same order, the same islands): only the rows'
    // places and inverses are taken again, not the chains, islands and
    // order (a fifth of the solver's setup at 100,000 chains)
    bool sameStructure = false;
    if (!kept && keptStructure_ && !exchange_ && keptKeys_.size() == nc && rows.size() == nc)
    {
        sameStructure = true;
        for (size_t k = 0; k < nc && sameStructure; ++k)
        {
            const Contact& c = cs[k];
            sameStructure = c.key == keptKeys_[k] && c.nA == rows[k].nA && c.nB == rows[k].nB;
        }
    }
    const bool structureKept = kept || sameStructure;
    keptStructure_ = false;
    int dofs = keptDofs_;
    if (structureKept)
    {
        // the chains' speeds at the kept offsets (the same chains, taken
        // in the same order), then the rows' impulses in the order a
        // gather applies them
        size_t nFlat = 0;
        for (const int ch : touched_)
        {
            const VecX& u = chains_[size_t(ch)].speeds();
            speedOffset_[size_t(ch)] = nFlat;
            std::copy(u.data(), u.data() + u.size(), flat_.data() + nFlat);
            nFlat += size_t(u.size());
        }
        for (size_t k = 0; k < nc; ++k)
        {
            if (k + ahead < nc) prefetchRows(rows[k + ahead]);
            Row& r = rows[k];
            if (!kept)
            {
                r.off = uint32_t(cs[k].off);
                invert(r);
            }
            takeImpulses(k, r);
        }
    }
    else
    {
        // One pass over the contacts gathers the speeds of the chains in
        // contact (each chain's on first use: O(contacts), not O(chains)) and
        // builds the rows; the passes after it read the rows and a 16-byte
        // record of each contact's chains and segments, not the contacts (a
        // pass each over a million contacts' records was a tenth of a dense
        // bed's step)
        // (speedOffset_ left all unset by the last solve, which resets only
        // the chains it took: O(contacts) a solve, not O(chains))
        if (speedOffset_.size() != chains_.size()) speedOffset_.assign(chains_.size(), size_t(-1));
        touched_.clear();
        touchedIndex_.resize(chains_.size());
        if (flat_.size() < dofsTotal_) flat_.resize(dofsTotal_);
        if (flat_.size() > size_t(std::numeric_limits<uint32_t>::max()))
        {
            throw std::length_error("ChainSystem::solve: the chains' speeds exceed 2^32 numbers");
        }
        size_t nFlat = 0;
        auto take = [&](const int ch)
        {
            if (speedOffset_[size_t(ch)] == size_t(-1))
            {
                const VecX& u = chains_[size_t(ch)].speeds();
                if (nFlat + size_t(u.size()) > flat_.size())
                {
                    for (const int t : touched_) speedOffset_[size_t(t)] = size_t(-1);
                    throw std::logic_error("ChainSystem::solve: the chains changed since they were indexed");
                }
                speedOffset_[size_t(ch)] = nFlat;
                std::copy(u.data(), u.data() + u.size(), flat_.data() + nFlat);
                nFlat += size_t(u.size());
                touchedIndex_[size_t(ch)] = int(touched_.size());
                touched_.push_back(ch);
            }
            return touchedIndex_[size_t(ch)];
        };

        // (the rows are kept by the system: no allocation per solve, which at
        // a million contacts the allocator would hand back to the kernel and
        // fault in again every time)
        rows.resize(nc);
        solvePairs_.resize(nc);
        for (size_t k = 0; k < nc; ++k)
        {
            const Contact& c = cs[k];
            SolvePair& q = solvePairs_[k];
            q.la = take(c.ca);
            q.lb = (c.nB > 0) ? take(c.cb) : -1;
            q.segA = chainFirst_[size_t(c.ca)] + c.sa;
            q.segB = (c.cb >= 0) ? chainFirst_[size_t(c.cb)] + c.sb : -1;
            Row& r = rows[k];
            r.off = uint32_t(c.off);
            r.uA = uint32_t(speedOffset_[size_t(c.ca)]);
            r.uB = (c.nB > 0) ? uint32_t(speedOffset_[size_t(c.cb)]) : 0;
            r.nA = int16_t(c.nA); r.nB = int16_t(c.nB);
            if (!exchange_) invert(r);
            takeImpulses(k, r);
        }

        // With an exchange, a shared chain in contact on n > 1 processors
        // has its mass split among them (Tonge, Benevolenski & Voroshilov,
        // ACM TOG 31(4), 2012: mass splitting for parallel rigid bodies): each
        // processor's rows see 1/n of its mass, and the copies take the mean of
        // their speeds after each sweep, a Gauss-Seidel iteration of the whole
        // that converges as a serial one does. Summing the copies' changes at
        // full mass instead is a Jacobi iteration between processors, which
        // need not converge (a chain pressed from both sides takes both
        // corrections). n: the processors holding contacts of the chain here
        if (exchange_)
        {
            auto here = [&](int k) { return speedOffset_[size_t(k)] != size_t(-1); };
            sumSharedFlags(here);
            for (const int k : sharedList_)
            {
                const int n = (here(k) ? 1 : 0) + int(std::lround(delta_[deltaOffset_[size_t(k)]]));
                splitN_[size_t(k)] = std::max(1, n);
            }
            auto splitOf = [&](const int l) { return l < 0 ? 1 : splitN_[size_t(touched_[size_t(l)])]; };
            // room for the rows of a split chain's contacts, copied with
            // the scaled K = n M^-1 J^T and their W
            size_t need = 0;
            for (size_t k = 0; k < nc; ++k)
            {
                const SolvePair& q = solvePairs_[k];
                if (splitOf(q.la) > 1 || splitOf(q.lb) > 1) need += size_t(rows[k].size());
            }
            // (after the built rows: the last solve's copies overwritten)
            if (arena_.size() < arenaUsed_ + need) arena_.resize(arenaUsed_ + need);
            checkRowPlaces(arenaUsed_ + need);
            size_t kUsed = arenaUsed_;
            for (size_t k = 0; k < nc; ++k)
            {
                Row& r = rows[k];
                const int sA = splitOf(solvePairs_[k].la);
                const int sB = splitOf(solvePairs_[k].lb);
                if (sA > 1 || sB > 1)
                {
                    double* copy = arena_.data() + kUsed;
                    const double* J = arena_.data() + r.off;
                    std::copy(J, J + r.size(), copy);
                    r.off = uint32_t(kUsed);
                    kUsed += size_t(r.size());
                    // W = n_A J_A K_A + n_B J_B K_B with the scaled K
                    double W[NR*NR] = {};
                    auto part = [&](const double* J, double* K, const int n, const int s)
                    {
                        if (s > 1)
                        {
                            for (int j = 0; j < NR*n; ++j) K[j] *= s;
                        }
                        for (int a = 0; a < NR; ++a)
                            for (int b = 0; b < NR; ++b)
                                for (int j = 0; j < n; ++j) W[a + NR*b] += J[a + NR*j]*K[j + n*b];
                    };
                    part(copy, copy + r.kA(), r.nA, sA);
                    if (r.nB > 0) part(copy + r.jB(), copy + r.kB(), r.nB, sB);
                    double* Wr = copy + r.w();
                    for (int a = 0; a < NR*NR; ++a) Wr[a] = W[a];
                }
                invert(r);
            }
        }

        // Islands: chains joined by contacts (walls, infinitely heavy, join
        // nothing). Each island is swept until it converges by itself, so its
        // result does not depend on other islands (a processor holding only
        // some of them gets the same as a serial run), and an island at rest
        // stops early. Within an island the contacts keep their height order.
        // (touched_ holds the chains in order of first use, touchedIndex_ maps
        // a chain to its place there, speedOffset_ to its speeds in flat_)
        islandOf_.assign(touched_.size(), 0);
        for (size_t k = 0; k < parent.size(); ++k) parent[k] = int(k);
        for (const SolvePair& q : solvePairs_)
        {
            if (q.lb >= 0)
            {
                const int a = find(q.la), b = find(q.lb);
                if (a != b) parent[std::max(a, b)] = std::min(a, b);
            }
        }
        // the contacts by island, each island's in their order: a counting
        // sort on the island (stable; a stable_sort allocated and took
        // O(n log n) every solve)
        order_.resize(nc);
        islandKey_.resize(nc);
        for (size_t k = 0; k < nc; ++k) islandKey_[k] = find(solvePairs_[k].la);
        {
            std::vector<size_t>& count = radixCount_;
            count.assign(touched_.size() + 1, 0);
            for (size_t k = 0; k < nc; ++k) ++count[size_t(islandKey_[k]) + 1];
            for (size_t i = 1; i <= touched_.size(); ++i) count[i] += count[i - 1];
            for (size_t k = 0; k < nc; ++k) order_[count[size_t(islandKey_[k])]++] = k;
        }

        // the chains' speeds all of one length (fibres alike): the sweeps'
        // loops over them fixed at compile time for the usual ones
        dofs = touched_.empty() ? -1 : chains_[touched_[0]].nDofs();
        for (const int ch : touched_)
        {
            if (chains_[ch].nDofs() != dofs) { dofs = -1; break; }
        }
    }
    const double tol = p_.tolerance;
    const int maxIt = p_.maxIterations;
    // one sweep of an island, forwards or (odd it) backwards; step: each
    // row's change into cgStep_ (nncg)
    auto sweepOnce = [&](size_t b0, size_t ni, int it, auto nDofs, const bool step = false)
    {
        constexpr int D = decltype(nDofs)::value;
        const double* arena = arena_.data();
        double* u = flat_.data();
        double maxdv = 0;
        for (size_t kk = 0; kk < ni; ++kk)
        {
            const size_t k = order_[b0 + ((it % 2 == 0) ? kk : ni - 1 - kk)];
            if (kk + ahead < ni)
            {
                prefetchRows(rows[order_[b0 + ((it % 2 == 0) ? kk + ahead : ni - 1 - ahead - kk)]]);
            }
            Row& r = rows[k];
            double* d = step ? cgStep_.data() + NR*k : nullptr;
            double dv;
            if constexpr (D > 0)
            {
                dv = (r.nB == 0)
                    ? relaxRow<NR, D, 0>(r, arena, u, wallsStill, mu, d)
                    : relaxRow<NR, D, D>(r, arena, u, wallsStill, mu, d);
            }
            else
            {
                dv = relaxRow<NR, -1, -1>(r, arena, u, wallsStill, mu, d);
            }
            maxdv = std::max(maxdv, dv);
        }
        return maxdv;
    };
    // nncg: the change of the sweep just made, r = lambda_k+1 - lambda_k,
    // and after the first a conjugate step along the last direction p:
    // beta = |r_k+1|^2/|r_k|^2, lambda += beta p (projected on the bounds
    // and the friction cone as a sweep projects, the change applied to the
    // speeds), p = beta p + r; beta > 1 starts again along r (Silcowitz,
    // Niebe & Erleben, The Visual Computer 26, 2010). rr: |r_k|^2 of the
    // island's last sweep (< 0: none yet)
    const bool conjugate = (p_.solver == "nncg");
    if (conjugate)
    {
        cgStep_.resize(size_t(NR)*nc);
        cgDir_.resize(size_t(NR)*nc);
    }
    auto conjugateStep = [&](size_t b0, size_t ni, double& rr)
    {
        double rrNew = 0;
        for (size_t kk = 0; kk < ni; ++kk)
        {
            const double* d = cgStep_.data() + NR*order_[b0 + kk];
            for (int a = 0; a < NR; ++a) rrNew += d[a]*d[a];
        }
        const double beta = (rr > 0) ? rrNew/rr : 2.0;
        rr = rrNew;
        if (!(beta <= 1))
        {
            for (size_t kk = 0; kk < ni; ++kk)
            {
                const size_t k = order_[b0 + kk];
                for (int a = 0; a < NR; ++a) cgDir_[NR*k + a] = cgStep_[NR*k + a];
            }
            return;
        }
        for (size_t kk = 0; kk < ni; ++kk)
        {
            const size_t k = order_[b0 + kk];
            Row& r = rows[k];
            double* p = cgDir_.data() + NR*k;
            const double* d = cgStep_.data() + NR*k;
            double l[NR], c[NR];
            for (int a = 0; a < NR; ++a) l[a] = r.lambda[a] + beta*p[a];
            l[0] = std::max(l[0], r.lo);
            projectOnFrictionCone<NR>(l, mu*l[0]);
            for (int a = 0; a < NR; ++a)
            {
                c[a] = l[a] - r.lambda[a];
                r.lambda[a] = l[a];
                p[a] = beta*p[a] + d[a];
            }
            impulse(r, c);
        }
    };
    // an island's solve in the statistics: stopped with its last sweep's
    // largest change dv (converged: below tol); a solve without friction
    // is the split impulse's, of the pseudo-velocities
    int& nSolved = friction ? stats_.solves : stats_.recoverySolves;
    int& nCapped = friction ? stats_.cappedSolves : stats_.cappedRecoverySolves;
    double& lastChange = friction ? stats_.maxLastChange : stats_.maxRecoveryChange;
    auto counted = [&](const double dv)
    {
        ++nSolved;
        if (!(dv < tol))
        {
            ++nCapped;
            lastChange = std::max(lastChange, dv);
        }
    };
    auto sweeps = [&](size_t b0, size_t ni, auto nDofs)
    {
        int it = 0;
        double dv = 0, rr = -1;
        for (; it < maxIt; ++it)
        {
            dv = sweepOnce(b0, ni, it, nDofs, conjugate);
            if (dv < tol) { ++it; break; }
            if (conjugate && it + 1 < maxIt) conjugateStep(b0, ni, rr);
        }
        counted(dv);
        return it;
    };
    // the island's work, its contacts times its sweeps, on their segments
    auto account = [&](size_t b0, size_t ni, int it)
    {
        stats_.contactSweeps += long(ni)*it;
        for (size_t kk = 0; kk < ni; ++kk)
        {
            const SolvePair& q = solvePairs_[order_[b0 + kk]];
            segWork_[size_t(q.segA)] += it;
            if (q.segB >= 0) segWork_[size_t(q.segB)] += it;
        }
    };

    // with an exchange, the islands that hold a shared chain are swept in
    // step with the other processors, below
    // (nb: its contacts of a shared chain, first: swept before the
    // messages go, the others while they travel)
    struct Pending { size_t b0, ni, nb; int it; double last; bool done; };
    std::vector<Pending> pending;
    if (exchange_)
    {
        islandShared_.assign(touched_.size(), 0);
        for (size_t t = 0; t < touched_.size(); ++t)
        {
            if (shared_[size_t(touched_[t])]) islandShared_[size_t(find(int(t)))] = 1;
        }
    }

    int itMax = 0;
    auto solveIsland = [&](size_t b0, size_t ni)
    {
        int it = 0;
        withDofs(dofs, [&](auto nDofs) { it = sweeps(b0, ni, nDofs); });
        itMax = std::max(itMax, it);
        account(b0, ni, it);
    };
    // with an exchange, the islands of this processor's chains alone are
    // solved while the messages of the shared ones travel (they share no
    // chain with them: the same results in any order)
    std::vector<std::pair<size_t, size_t>>& local = localIslands_;
    local.clear();
    for (size_t b0 = 0; b0 < nc;)
    {
        size_t b1 = b0 + 1;
        while (b1 < nc && islandKey_[order_[b1]] == islandKey_[order_[b0]]) ++b1;
        const size_t ni = b1 - b0;
        if (exchange_ && islandShared_[size_t(islandKey_[order_[b0]])])
        {
            pending.push_back({b0, ni, ni, 0, 0.0, false});
        }
        else if (exchange_)
        {
            local.push_back({b0, ni});
        }
        else
        {
            solveIsland(b0, ni);
        }
        b0 = b1;
    }
    // Each shared island's contacts of a shared chain first, the others
    // after them, each part in its order: a round sweeps the first part,
    // sends the shared chains' changes (only those contacts change them)
    // and sweeps the rest while the messages travel (those contacts read
    // no shared chain's speeds, which the messages change): the same
    // Gauss-Seidel sweep in another order, the messages' time hidden
    if (!pending.empty())
    {
        std::vector<size_t>& rest = partScratch_;
        for (Pending& I : pending)
        {
            rest.clear();
            size_t j = I.b0;
            for (size_t kk = I.b0; kk < I.b0 + I.ni; ++kk)
            {
                const Contact& c = cs[order_[kk]];
                const bool edge = shared_[size_t(c.ca)] || (c.cb >= 0 && c.nB > 0 && shared_[size_t(c.cb)]);
                if (edge) order_[j++] = order_[kk];
                else rest.push_back(order_[kk]);
            }
            I.nb = j - I.b0;
            std::copy(rest.begin(), rest.end(), order_.begin() + long(j));
        }
    }
    // one sweep of the next local island (false: none left); an island's
    // sweeps one at a time, as sweeps() takes them, so that the messages
    // are not kept waiting by a large island
    size_t nextLocal = 0;
    int localIt = 0;
    auto localSweep = [&]()
    {
        if (nextLocal >= local.size()) return false;
        const size_t b0 = local[nextLocal].first, ni = local[nextLocal].second;
        double dv = 0;
        withDofs(dofs, [&](auto nDofs) { dv = sweepOnce(b0, ni, localIt, nDofs); });
        ++localIt;
        if (dv < tol || localIt >= maxIt)
        {
            counted(dv);
            itMax = std::max(itMax, localIt);
            account(b0, ni, localIt);
            ++nextLocal;
            localIt = 0;
        }
        return true;
    };

    if (exchange_)
    {
        // Each processor sweeps its own contacts of the shared islands, then
        // the copies of each shared chain take the others' changes. An
        // island stops when its last sweep changed less than the tolerance
        // and no other processor changed its chains (as a serial island
        // converges by itself); all stop when every island has
        std::vector<int>& pendingOf = pendingOf_;   // root -> pending island
        std::vector<int>& roots = roots_;
        roots.resize(touched_.size());
        for (size_t t = 0; t < touched_.size(); ++t) roots[t] = find(int(t));
        pendingOf.assign(touched_.size(), -1);
        for (size_t i = 0; i < pending.size(); ++i)
        {
            pendingOf[size_t(islandKey_[order_[pending[i].b0]])] = int(i);
        }
        auto speedsOf = [&](int k)
        {
            return speedOffset_[size_t(k)] != size_t(-1)
                ? flat_.data() + speedOffset_[size_t(k)] : chains_[size_t(k)].speedsRef().data();
        };
        // the changes sent with x; then (while the messages travel) the
        // caller's work, and the local islands until the messages are in;
        // the largest x of all processors
        auto share = [&](double x, auto&& meanwhile)
        {
            for (const int k : sharedList_)
            {
                const double* u = speedsOf(k);
                const size_t o = deltaOffset_[size_t(k)];
                for (int j = 0; j < chains_[size_t(k)].nDofs(); ++j)
                {
                    delta_[o + j] = u[j] - sharedBase_[o + j];
                }
            }
            beginDeltas(x);
            meanwhile();
            while (!exchange_->ready() && localSweep()) {}
            return endDeltas();
        };
        // the impulses applied before the sweeps (warm starts, restitution)
        // are whole ones: summed
        share(0, [] {});
        for (const int k : sharedList_)
        {
            double* u = speedsOf(k);
            const size_t o = deltaOffset_[size_t(k)];
            for (int j = 0; j < chains_[size_t(k)].nDofs(); ++j)
            {
                u[j] += delta_[o + j];
                sharedBase_[o + j] = u[j];
            }
        }
        // each round's messages carry whether the processor's islands were
        // still going after the last: when none was, this round swept
        // nothing anywhere and all stop (one round of messages a sweep,
        // not a round and an all-reduce; the same sweeps, at most maxIt
        // rounds)
        int g = 0;
        bool active = true;
        for (; g < maxIt; ++g)
        {
            for (Pending& I : pending)
            {
                if (I.done) continue;
                withDofs(dofs, [&](auto nDofs) { I.last = sweepOnce(I.b0, I.nb, I.it, nDofs); });
            }
            auto inner = [&]
            {
                for (Pending& I : pending)
                {
                    if (I.done) continue;
                    withDofs
                    (
                        dofs,
                        [&](auto nDofs)
                        {
                            I.last = std::max(I.last, sweepOnce(I.b0 + I.nb, I.ni - I.nb, I.it, nDofs));
                        }
                    );
                    ++I.it;
                }
            };
            if (!(share(active ? 1.0 : 0.0, inner) > 0)) break;
            for (Pending& I : pending) I.done = I.last < tol || I.it >= maxIt;
            for (const int k : sharedList_)
            {
                double* u = speedsOf(k);
                const size_t o = deltaOffset_[size_t(k)];
                const int n = splitN_[size_t(k)];
                bool moved = false;
                for (int j = 0; j < chains_[size_t(k)].nDofs(); ++j)
                {
                    const double remote = delta_[o + j];
                    if (remote != 0) moved = true;
                    if (n > 1)
                    {
                        // the mean of the copies' speeds
                        const double own = u[j] - sharedBase_[o + j];
                        u[j] = sharedBase_[o + j] + (own + remote)/n;
                    }
                    else if (remote != 0)
                    {
                        u[j] += remote;     // one copy alone changed it
                    }
                    sharedBase_[o + j] = u[j];
                }
                if (moved && speedOffset_[size_t(k)] != size_t(-1))
                {
                    const int i = pendingOf[size_t(roots[size_t(touchedIndex_[size_t(k)])])];
                    if (i >= 0 && pending[size_t(i)].it < maxIt) pending[size_t(i)].done = false;
                }
            }
            active = false;
            for (const Pending& I : pending) active = active || !I.done;
        }
        itMax = std::max(itMax, g);
        for (const Pending& I : pending)
        {
            account(I.b0, I.ni, I.it);
            counted(I.last);
        }
        while (localSweep()) {}
        baseTaken_ = false;
    }

    for (const int ch : touched_)
    {
        VecX& u = chains_[ch].speedsRef();
        std::copy(flat_.data() + speedOffset_[ch], flat_.data() + speedOffset_[ch] + u.size(), u.data());
        speedOffset_[ch] = size_t(-1);
    }
    // the impulses back into the contacts, and the kept rows' keys, in one
    // pass (each a pass over a million contacts out of cache)
    // (the structure taken again: the keys are the kept ones already)
    const bool keep = (rowsMode == Rows::keep && !exchange_);
    const bool newKeys = keep && !structureKept;
    if (newKeys) keptKeys_.resize(nc);
    for (size_t k = 0; k < nc; ++k)
    {
        Contact& c = cs[k];
        for (int a = 0; a < NR; ++a) c.lambda(a) = rows[k].lambda[a];
        if (newKeys) keptKeys_[k] = c.key;
    }
    if (keep)
    {
        keptRows_ = true;
        keptDofs_ = dofs;
    }
    keptStructure_ = keep || structureKept;
    return itMax;
}


bool ChainSystem::sameAsKept(const std::vector<Contact>& cs) const
{
    if (!keptRows_ || exchange_ || cs.size() != keptKeys_.size()) return false;
    for (size_t k = 0; k < cs.size(); ++k)
    {
        if (cs[k].key != keptKeys_[k]) return false;
    }
    return true;
}

template int ChainSystem::solveT<2>(std::vector<Contact>&, bool, bool, Rows);
template int ChainSystem::solveT<3>(std::vector<Contact>&, bool, bool, Rows);


void ChainSystem::warmStart
(
    std::vector<Contact>& cs, const KeyCache& cache
)
{
    // The contacts come in the order of their heights, the memory in the
    // order of the keys: looked up in the order of the keys (keyOrder), in
    // one walk through the memory; the solve applies them in the
    // contacts' order to the speeds it gathers, the same sums as a lookup
    // and an impulse per contact. (A bisection per contact took 8.9 % of
    // the 1,000-chain impulse bed's time, the memory's sort when stored
    // 7.7 %; a walk from the last one found, in the contacts' order,
    // started each search from a cold place in the memory; the impulses
    // applied to the chains here, 5 % at 10,000 chains, each a visit to a
    // chain out of cache.)
    keyOrder(cs);
    std::vector<const Vec3*>& found = memoryFound_;
    found.assign(cs.size(), nullptr);
    auto it = cache.begin();
    const auto end = cache.end();
    for (const auto& e : keyOrder_)
    {
        while (it != end && it->first < e.first) ++it;
        if (it == end) break;
        if (it->first == e.first) found[e.second] = &it->second;
    }
    for (size_t k = 0; k < cs.size(); ++k)
    {
        Contact& c = cs[k];
        if (!found[k])
        {
            c.lambda.setZero();     // (a list taken again may hold the last solve's)
            continue;
        }
        Vec3 l = *found[k];
        l(0) = std::max(l(0), c.lo);
        c.lambda = l;
    }
}


void ChainSystem::store
(
    const std::vector<Contact>& cs, KeyCache& cache, const bool ordered
) const
{
    // in the order of the keys: the memory needs no sort (the keys sorted
    // again, unless warmStart just sorted these: 2.9 % of a 10,000-chain
    // bed's time went to keyOrder with both sorting)
    if (!ordered) keyOrder(cs);
    else if (keyOrder_.size() != cs.size())
    {
        throw std::logic_error("ChainSystem::store: the contacts are not the ones warmStart ordered");
    }
    cache.clear();
    cache.reserve(cs.size());
    // (each contact's impulse fetched a few ahead: the contacts are read
    // out of their order)
    constexpr size_t ahead = 8;
    const size_t n = keyOrder_.size();
    for (size_t i = 0; i < n; ++i)
    {
        if (i + ahead < n) __builtin_prefetch(&cs[keyOrder_[i + ahead].second].lambda);
        const auto& e = keyOrder_[i];
        const Vec3& l = cs[e.second].lambda;
        if (l(0) > 0) cache.insert(e.first, l);
    }
    cache.finish(strayKeys());
}


void ChainSystem::keyOrder(const std::vector<Contact>& cs) const
{
    // (the keys copied out first: the sorts then touch 16 bytes a contact,
    // not the contacts)
    const size_t n = cs.size();
    const uint64_t stray = strayKeys();
    const size_t nSeg = size_t(indexedSegments());
    auto& kv = keyScratch_;
    // the same keys in the same order as the last call's (the end of a
    // sub-step's contacts taken again by the next one: a bed at rest), for
    // the same segments: the order found then holds
    bool same = (kv.size() == n && keyOrder_.size() == n && keyOrderSegments_ == nSeg);
    for (size_t k = 0; k < n && same; ++k) same = (kv[k].first == cs[k].key);
    if (same) return;
    keyOrderSegments_ = nSeg;
    kv.resize(n);
    for (size_t k = 0; k < n; ++k) kv[k] = {cs[k].key, uint32_t(k)};
    // few contacts among many segments (a dilute cloud): sorted whole, in
    // O(n log n), not by a count over every segment, O(segments) a call
    // (the buckets follow the keys' order, the stray keys above all others:
    // the same order)
    if (16*n < nSeg)
    {
        keyOrder_ = kv;
        std::sort(keyOrder_.begin(), keyOrder_.end());
        return;
    }
    // by the key's first segment; bucket nSeg: the stray keys
    bucketSort
    (
        kv, keyOrder_, nSeg + 1,
        [&](const std::pair<uint64_t, uint32_t>& e)
        {
            return e.first >= stray ? nSeg : std::min(size_t(e.first >> 36), nSeg);
        },
        [](const std::pair<uint64_t, uint32_t>& x, const std::pair<uint64_t, uint32_t>& y)
        {
            return x < y;
        },
        radixCount_
    );
}


// * * * * * * * * * * * * * * * Soft contacts  * * * * * * * * * * * * * * //

void ChainSystem::takeSegments(size_t k, double& d2)
{
    const Chain& C = chains_[k];
    const int n = C.nSegments();
    const size_t first = size_t(chainFirst_[k]);
    vScratch_.resize(size_t(n));
    wScratch_.resize(size_t(n));
    C.segmentVelocities(vScratch_.data(), wScratch_.data());
    for (int i = 0; i < n; ++i)
    {
        const SegmentProperties& sp = C.segment(i);
        const size_t j = first + size_t(i);
        segEnds_[j] = {C.segmentStart(i), C.segmentEnd(i), sp.radius()};
        segMotion_[j] = {C.centre(i), vScratch_[size_t(i)], wScratch_[size_t(i)], sp.mass()};
        if (candValid_)
        {
            d2 = std::max(d2, (segEnds_[j].a - refStart_[j]).squaredNorm());
            d2 = std::max(d2, (segEnds_[j].b - refEnd_[j]).squaredNorm());
        }
    }
}


void ChainSystem::handContactForces(size_t k)
{
    Chain& C = chains_[k];
    const size_t first = size_t(chainFirst_[k]);
    auto& F = C.contactForce();
    auto& T = C.contactTorque();
    for (int i = 0; i < C.nSegments(); ++i)
    {
        F[size_t(i)] = segForce_[first + size_t(i)];
        T[size_t(i)] = segTorque_[first + size_t(i)];
    }
}


void ChainSystem::softContactForces(bool taken, double d2)
{
    // each segment's ends and motion, in the order of the segments: the
    // contacts read them from arrays, not from their chains (a chain's
    // point velocity sums over all its segments; here once per segment,
    // not twice per contact). Taken by the caller with the drift, while
    // each chain is in cache, or here
    const size_t nSeg = owner_.size();
    if (!taken)
    {
        segEnds_.resize(nSeg);
        segMotion_.resize(nSeg);
        d2 = candValid_ ? 0.0 : -1.0;
        for (size_t k = 0; k < chains_.size(); ++k) takeSegments(k, d2);
    }
    findCandidates(0.0, d2);
    segForce_.assign(nSeg, Vec3::Zero());
    segTorque_.assign(nSeg, Vec3::Zero());

    KeyCache& history = historyNew_;
    history.clear();
    history.reserve(softContacts_.size());
    softContacts_.clear();
    stats_.maxOverlap = 0;
    int nTouch = 0;
    size_t hint = 0;
    // forces summed in the candidates' order (by segment, whenever the
    // list was searched)
    forEachContact
    (
        0.0,
        [&](const PointContact& c)
        {
            softContacts_.push_back({c.a, c.b, c.wall});
            if (c.gap >= 0) return;
            ++nTouch;
            const SegmentMotion& A = segMotion_[c.a];
            const Vec3 rA = c.pA - A.c;
            Vec3 vB;
            double mEff, rEff;
            if (!c.wall)
            {
                const SegmentMotion& B = segMotion_[c.b];
                vB = B.v + B.w.cross(c.pB - B.c);
                mEff = A.m*B.m/(A.m + B.m);
                const double rA = segEnds_[c.a].r, rB = segEnds_[c.b].r;
                rEff = rA*rB/(rA + rB);
            }
            else
            {
                vB = walls_[c.b].velocityAt(c.pB);
                mEff = A.m;
                rEff = segEnds_[c.a].r;
            }
            const Vec3 rel = A.v + A.w.cross(rA) - vB;
            SoftContactState st;
            st.overlap = -c.gap;
            st.vn = rel.dot(c.n);
            st.vt = rel - st.vn*c.n;
            st.mEff = mEff;
            st.rEff = rEff;
            st.dt = stats_.h;
            Vec3 hist = Vec3::Zero();
            if (const Vec3* it = history_.find(c.key, hint))
            {
                hist = *it - it->dot(c.n)*c.n;      // rotate into the tangent plane
            }
            double Fn;
            Vec3 Ft;
            model_->force(st, hist, Fn, Ft);
            history.insert(c.key, hist);
            stats_.maxOverlap = std::max(stats_.maxOverlap, -c.gap);

            // a line contact resolved at n points shares one contact's force
            const Vec3 F = c.weight*(Fn*c.n + Ft);
            segForce_[c.a] += F;
            segTorque_[c.a] += rA.cross(F);
            if (!c.wall)
            {
                segForce_[c.b] -= F;
                segTorque_[c.b] -= (c.pB - segMotion_[c.b].c).cross(F);
            }
        },
        true
    );
    history.finish(strayKeys());
    history_.swap(history);
    stats_.nContacts = nTouch;
}


void ChainSystem::computeAccelerations()
{
    const bool soft = !model_->impulsive();
    if (soft) softContactForces();
    for (size_t k = 0; k < chains_.size(); ++k)
    {
        if (soft) handContactForces(k);
        chains_[k].computeAcceleration(p_.gravity);
    }
}


// * * * * * * * * * * * * * * * * * Stepping * * * * * * * * * * * * * * * //

void ChainSystem::chainsOf(const std::vector<Contact>& cs, std::vector<int>& out)
{
    // in ascending order: marks, then one pass over the chains (a sort of
    // the contacts' chains cost O(n log n) at a million contacts)
    out.clear();
    auto& mark = chainMark_;
    mark.assign(chains_.size(), 0);
    for (const Contact& c : cs)
    {
        mark[size_t(c.ca)] = 1;
        if (c.nB > 0) mark[size_t(c.cb)] = 1;
    }
    markedChains(out);
}


void ChainSystem::markedChains(std::vector<int>& out) const
{
    out.clear();
    for (size_t k = 0; k < chainMark_.size(); ++k)
    {
        if (chainMark_[k]) out.push_back(int(k));
    }
}


void ChainSystem::setExchange
(
    Exchange* ex,
    const std::vector<long>& key,
    const std::vector<char>& owned,
    const std::vector<char>& shared
)
{
    if (!ex)
    {
        if (exchange_) candValid_ = false;
        exchange_ = nullptr;
        sharedList_.clear();
        baseTaken_ = false;
        return;
    }
    if (!model_->impulsive() || p_.exactImpactTiming)
    {
        throw InputError
        (
            "setExchange: contacts resolved once across processors need the "
            "impulse model without exactImpactTiming"
        );
    }
    const size_t n = chains_.size();
    if (key.size() != n || owned.size() != n || shared.size() != n)
    {
        throw InputError("setExchange: one key, owned and shared flag per chain expected");
    }
    // the candidates were chosen by the rule (resolvesHere)
    if (ex != exchange_ || key != chainKey_ || owned != owned_) candValid_ = false;
    // chains whose owner changed: the contacts another processor resolved
    // until now may be resolved here, without their memory
    handedOver_.assign(n, 0);
    {
        std::unordered_map<long, char> before;
        before.reserve(chainKey_.size());
        for (size_t k = 0; k < chainKey_.size() && k < owned_.size(); ++k) before[chainKey_[k]] = owned_[k];
        for (size_t k = 0; k < n; ++k)
        {
            const auto it = before.find(key[k]);
            if (it != before.end() && it->second != owned[k]) handedOver_[k] = 1;
        }
    }
    exchange_ = ex;
    chainKey_ = key;
    owned_ = owned;
    shared_ = shared;
    sharedList_.clear();
    deltaOffset_.assign(n, size_t(-1));
    size_t off = 0;
    for (size_t k = 0; k < n; ++k)
    {
        if (!shared[k]) continue;
        sharedList_.push_back(int(k));
        deltaOffset_[k] = off;
        off += size_t(chains_[k].nDofs());
    }
    delta_.assign(off, 0.0);
    sharedBase_.assign(off, 0.0);
    splitN_.assign(n, 1);           // (a solve sets the shared chains')
    baseTaken_ = false;
}


void ChainSystem::beginShared()
{
    if (!exchange_) return;
    for (const int k : sharedList_)
    {
        const VecX& u = chains_[size_t(k)].speeds();
        std::copy(u.data(), u.data() + u.size(), sharedBase_.data() + deltaOffset_[size_t(k)]);
    }
    baseTaken_ = true;
}


void ChainSystem::mergeInto(std::vector<int>& chains, const std::vector<int>& more)
{
    if (more.empty()) return;
    std::vector<int>& both = mergeScratch_;
    both.clear();
    std::set_union
    (
        chains.begin(), chains.end(), more.begin(), more.end(), std::back_inserter(both)
    );
    chains.swap(both);
}


void ChainSystem::exchangeDeltas()
{
    exchange_->sumChanges
    (
        chains_, [&](int k) { return delta_.data() + deltaOffset_[size_t(k)]; }
    );
}


void ChainSystem::beginDeltas(const double x)
{
    exchange_->beginSum
    (
        chains_, [&](int k) { return delta_.data() + deltaOffset_[size_t(k)]; }, x
    );
}


double ChainSystem::endDeltas()
{
    return exchange_->endSum
    (
        chains_, [&](int k) { return delta_.data() + deltaOffset_[size_t(k)]; }
    );
}


void ChainSystem::sumSharedFlags(const std::function<bool(int)>& flag)
{
    for (const int k : sharedList_)
    {
        double* d = delta_.data() + deltaOffset_[size_t(k)];
        std::fill(d, d + chains_[size_t(k)].nDofs(), 0.0);
        d[0] = flag(k) ? 1 : 0;
    }
    exchangeDeltas();
}


bool ChainSystem::wallKept(const Contact& c, const double maxGap) const
{
    // Only a contact behind the wall (a gap below -r: Wall::contacts gave
    // it the depth along the face's normal) can be one a search within
    // maxGap does not find although it touches: one in front farther than
    // maxGap neither touches nor closes in the step, and stays, as a
    // segment pair's does (not copying a list of a million contacts after
    // the first one left out). The wall's geometric contact: the point on
    // the axis (the contact's is on the surface, and taken back from a
    // periodic image), along the wall's own normal
    const double r = chains_[size_t(c.ca)].segment(c.sa).radius();
    if (!(c.gap < -r)) return true;
    const Wall& W = walls_[size_t(c.sb)];
    const ContactPoints& P = points_[c.geo];
    GeometricContact g;
    g.pA = P.pA + r*W.normal();
    if (!periodic_.empty())
    {
        // the image's shift code in the key: the one that gives back
        // exactly this segment and wall (decodeContactKey, which knows
        // neither, takes the first code that gives a valid pair)
        const uint64_t ab =
            (uint64_t(chainFirst_[size_t(c.ca)] + c.sa) << 32) | uint64_t(owner_.size() + size_t(c.sb));
        const int np = int(periodic_.size());
        for (int code = -np; code <= np; ++code)
        {
            if (((c.key ^ contactKey(0, 0, 0, code)) >> 4) == ab)
            {
                if (code != 0) g.pA += shiftOf(code);
                break;
            }
        }
    }
    g.pB = P.pB;
    g.gap = c.gap;
    return W.foundWithin(g, r, maxGap, p_.dim);
}


double ChainSystem::pairGrowth(double h, double factor, double v) const
{
    // half of detectionGap's bound for a pair: v h + (g h^2 + d_min/10)/2,
    // v: the chain's fastest point's speed (for a wall, the fastest wall's)
    const double g = p_.gravity.norm();
    const double cap = 0.5*std::max(0.0, baseMargin_);
    const double vv = factor*v;
    if (!std::isfinite(vv)) return cap;
    return std::min(cap, vv*h + 0.5*(g*h*h + 0.1*minDiameter_));
}


void ChainSystem::growSegments(const std::vector<double>& perChain)
{
    segGrow_.resize(owner_.size());
    for (size_t k = 0; k < owner_.size(); ++k) segGrow_[k] = perChain[size_t(owner_[k].first)];
}


double ChainSystem::substep(double hMax)
{
    // the speeds and displacements the last sub-step left, if nothing has
    // touched the chains since
    const bool scanned = scanCurrent();
    // (and no chain changed since: the last sub-step's contacts hold)
    const bool untouched = scanned && !changedSinceScan_;
    scanValid_ = false;
    changedSinceScan_ = false;
    const double hNominal = hMax;
    update();
    specApproach_.clear();
    double h = hMax;
    const bool impulsive = model_->impulsive();
    // touch: impacts land within it (exact timing). A contact within the
    // envelope slop that approaches slower than the restitution threshold
    // is resting: held at velocity level, never bounced, never a reason to
    // cut the step, so a bed at rest holds still from step to step
    const double touch = 1e-6*minDiameter_;
    const double slop = 1e-3*minDiameter_;
    const double vRest = p_.contact.restitutionThreshold;
    auto resting = [&](double gap, double vn)
    {
        return gap <= touch || (gap <= slop && vn > -vRest);
    };
    bool closureLeft = false;   // a contact closes within h and no cut was made

    if (impulsive && !chains_.empty())
    {
        // the speeds and displacements the last sub-step left, or (the
        // chains changed since) taken now
        if (!scanned)
        {
            for (size_t k = 0; k < chains_.size(); ++k) scanChain(k);
        }
        double d2;
        const double vChains = scannedMax(d2);
        vMaxStep_ = std::max(std::max(vChains, maxWallSpeed()), vDetect_);
        const double gapMax = detectionGap(h, vMaxStep_);
        // each pair within the gap its own two chains can close in the
        // step, (v_a + v_b) h + g h^2 + d_min/10 (for a pair of slow chains
        // in a bed a small part of the fastest pair's 2 v_max h + ...): a
        // pair farther apart can neither touch nor close deep within the
        // step, so the speculative pass holds the same contacts as with the
        // fastest pair's gap for all, and a parallel run's processors find
        // the same ones (the pair's chains have the same speeds on both)
        const double wallHalf = pairGrowth(h, 1.0, maxWallSpeed());
        for (size_t k = 0; k < chains_.size(); ++k) chainGrow_[k] = pairGrowth(h, 1.0, chainSpeed_[k]);
        bool reuse = untouched && candValid_ && reuseValid_ && wallHalf <= nextWallHalf_;
        for (size_t k = 0; k < chains_.size() && reuse; ++k) reuse = chainGrow_[k] <= nextGrow_[k];
        // (a list the caller's changes made useless: a parallel run's
        // ghosts are set anew before every sub-step)
        if (reuse) unused_ = 0;
        else if (reuseValid_ && !(untouched && candValid_)) ++unused_;
        reuseValid_ = false;
        if (reuse)
        {
            // the last sub-step's end found these contacts, and built their
            // rows, at this very configuration and within gaps at least
            // these: the same contacts, in the same order (those farther
            // apart than these gaps neither touch nor close in the step),
            // less the wall contacts behind a face that a search within
            // these gaps would not find (found by their distance from the
            // face, not their depth: a wider search holds more of them)
            // (allTouch_: they are the list, the impulses and bounds of the
            // last solve in them, which warmStart and the pass below set)
            if (!allTouch_) contacts_.swap(touchScratch_);
            // (wallKept holds for all when no wall contact is behind its
            // face, which the rows' pass found)
            if (wallBehindFace_)
            {
                contacts_.erase
                (
                    std::remove_if
                    (
                        contacts_.begin(), contacts_.end(),
                        [&](const Contact& c)
                        {
                            return c.cb < 0 && !wallKept(c, chainGrow_[size_t(c.ca)] + wallHalf);
                        }
                    ),
                    contacts_.end()
                );
            }
        }
        else
        {
            findCandidates(gapMax, d2);
            growSegments(chainGrow_);
            narrowPhase(gapMax, contacts_, segGrow_.data(), wallHalf);
            buildRows(contacts_);
        }

        if (p_.exactImpactTiming && cutsLeft_ > 0)
        {
            const int nr = nRows();
            double sMin = h;
            for (Contact& c : contacts_)
            {
                const double vn = normalVelocity(c);
                if (resting(c.gap, vn)) continue;
                ConstRowMap JA(arena_.data() + c.off, nr, c.nA);
                double an = JA.row(0).dot(chains_[c.ca].acceleration());
                if (c.nB > 0)
                {
                    ConstRowMap JB(arena_.data() + offJB(c, nr), nr, c.nB);
                    an -= JB.row(0).dot(chains_[c.cb].acceleration());
                }
                // smallest s > 0 with gap + vn s + an s^2/2 = 0
                double s = -1;
                if (std::abs(an) < 1e-300)
                {
                    if (vn < 0) s = -c.gap/vn;
                }
                else
                {
                    const double disc = vn*vn - 2*an*c.gap;
                    if (disc >= 0)
                    {
                        // numerically stable roots of an/2 s^2 + vn s + gap
                        const double q = -(vn + std::copysign(std::sqrt(disc), vn));
                        const double r1 = q/an;
                        const double r2 = (q != 0) ? 2*c.gap/q : -1;
                        for (const double r : {r1, r2})
                        {
                            if (r > 0 && (s < 0 || r < s)) s = r;
                        }
                    }
                }
                if (s > 0 && s < sMin) sMin = s;
            }
            if (sMin < h && sMin > 1e-9*h)
            {
                h = sMin;
                --cutsLeft_;
                stats_.shortened = true;
            }
            else if (sMin < h)
            {
                closureLeft = true;
            }
        }
        else
        {
            closureLeft = true;
        }
    }

    // kick (a soft model's goes with the drift below): each chain in a
    // contact when the pass over the contacts below first meets it (its
    // speeds and acceleration read there anyway), every other one with its
    // drift, before its speeds are first read; only with an exchange
    // (parallelContacts once: the shared chains' speeds go to the other
    // processors) all of them here. A pass over every chain's speeds and
    // accelerations fewer a sub-step (a dilute cloud of 100,000 chains
    // spent 3 % of its time in it, each chain a miss in the cache)
    std::vector<char>& kicked = kicked_;
    const bool kickAll = impulsive && exchange_;
    if (kickAll)
    {
        for (Chain& c : chains_) c.speedsRef() += 0.5*h*c.acceleration();
    }
    else if (impulsive)
    {
        kicked.assign(chains_.size(), 0);
    }
    auto kick = [&](const int k)
    {
        if (kicked[size_t(k)]) return;
        kicked[size_t(k)] = 1;
        Chain& c = chains_[size_t(k)];
        c.speedsRef() += 0.5*h*c.acceleration();
    };

    bool pseudo = false;
    if (impulsive && (!contacts_.empty() || exchange_))
    {
        // Resting contacts keep from closing further. Open contacts are
        // left to the impact time search or, when the step was not cut at
        // them, let through to be restituted at the end of the step (Moreau
        // time stepping), unless they would end deeper than a quarter
        // radius: those may close by their gap at most (speculative
        // contacts, inelastic), which prevents tunnelling.
        const double deep = 0.125*minDiameter_;
        // (scratch kept by the system: no allocation per sub-step)
        std::vector<double>& approach = approachScratch_;   // -v_n of a speculative impact, else 0
        approach.clear();
        size_t nActive = 0;
        for (Contact& c : contacts_)
        {
            c.lo = 0;
            if (!kickAll)
            {
                kick(c.ca);
                if (c.nB > 0) kick(c.cb);
            }
            const double vn = normalVelocity(c);
            double a = -1;      // not taken
            if (resting(c.gap, vn))
            {
                c.target = (c.gap > 0) ? -c.gap/h : 0.0;
                a = 0;
            }
            else if (closureLeft && -(c.gap + h*vn) > deep)
            {
                c.target = -c.gap/h;
                a = -vn;
            }
            approach.push_back(a);
            if (a >= 0) ++nActive;
        }
        // all of them (a bed at rest): solved where they are, without a
        // copy (the end of the sub-step finds the contacts anew)
        std::vector<Contact>* taken = &contacts_;
        if (nActive < contacts_.size())
        {
            std::vector<Contact>& some = activeScratch_;
            some.clear();
            size_t j = 0;
            for (size_t k = 0; k < contacts_.size(); ++k)
            {
                if (approach[k] < 0) continue;
                some.push_back(contacts_[k]);
                approach[j++] = approach[k];
            }
            approach.resize(j);
            taken = &some;
        }
        std::vector<Contact>& active = *taken;
        beginShared();
        warmStart(active, specCache_);
        // (the rows the last sub-step's end kept for these same contacts,
        // at this same configuration, when it found no others: a bed at
        // rest)
        const bool sameRows = (taken == &contacts_) && sameAsKept(active);
        stats_.iterations += solve(active, true, true, sameRows ? Rows::kept : Rows::build);
        store(active, specCache_, true);
        // the impacts stopped here at contact: the end of the step sends
        // them apart at e times their approach speed
        for (size_t k = 0; k < active.size(); ++k)
        {
            if (approach[k] > 0) specApproach_[active[k].key] = approach[k];
        }

        // Overlaps are removed by a split impulse: pseudo-velocities that
        // move the positions apart (at most recoverySpeed) in this drift
        // and are then forgotten, so they add no kinetic energy
        std::vector<Contact>& pen = penScratch_;
        pen.clear();
        for (const Contact& c : active)
        {
            if (c.gap < -slop)
            {
                pen.push_back(c);
                Contact& q = pen.back();
                q.target = std::min(-(c.gap + slop)/h, p_.contact.recoverySpeed);
                q.lambda.setZero();
            }
        }
        if (anywhere(!pen.empty()))
        {
            // only the chains of overlapping contacts take part (and, in
            // parallel, every shared chain: all copies alike)
            pseudo = true;
            chainsOf(pen, pseudoChains_);
            addShared(pseudoChains_);
            uSave_.resize(chains_.size());
            for (const int k : pseudoChains_)
            {
                uSave_[k] = chains_[k].speeds();
                chains_[k].speedsRef().setZero();
            }
            beginShared();
            stats_.iterations += solve(pen, false);
            for (const int k : pseudoChains_)
            {
                chains_[k].speedsRef().swap(uSave_[k]);     // uSave_ = pseudo
                chains_[k].speedsRef() += uSave_[k];        // drift with u + pseudo
            }
        }
    }

    wallMoved_ += h*maxWallSpeed();     // the candidates' budget (0: no wall moves)
    for (Wall& w : walls_)
    {
        if (!w.moves()) continue;
        w.advance(h);
        facesDirty_ = true;         // moved faces go back into the grid
    }
    t_ += h;
    stats_.h = h;

    // drift, then the kick, implicit in the velocity-dependent terms
    // (centripetal, gyroscopic, joint damping) by one fixed-point
    // iteration, which keeps the local error O(h^3); contact forces stay at
    // their midpoint value. A chain's drift and kick need only its own
    // state (the soft contact forces aside, summed first over all the
    // drifted chains), so they run in one pass over the chains, each chain
    // warm in cache from its drift to its kick.
    if (!impulsive)
    {
        segEnds_.resize(owner_.size());
        segMotion_.resize(owner_.size());
        double d2 = candValid_ ? 0.0 : -1.0;
        for (size_t k = 0; k < chains_.size(); ++k)
        {
            Chain& c = chains_[k];
            c.speedsRef() += 0.5*h*c.acceleration();
            c.drift(h);
            takeSegments(k, d2);
        }
        softContactForces(true, d2);
    }
    VecX& uHalf = uHalf_;
    size_t nextPseudo = 0;
    for (size_t k = 0; k < chains_.size(); ++k)
    {
        Chain& c = chains_[k];
        if (impulsive)
        {
            if (!kickAll) kick(int(k));
            c.drift(h);
            // the split impulse's pseudo-speeds moved the positions only
            if
            (
                pseudo && nextPseudo < pseudoChains_.size()
             && pseudoChains_[nextPseudo] == int(k)
            )
            {
                c.speedsRef() -= uSave_[k];
                ++nextPseudo;
            }
        }
        if (!impulsive) handContactForces(k);
        c.computeAcceleration(p_.gravity);
        uHalf = c.speeds();
        c.speedsRef() = uHalf + 0.5*h*c.acceleration();
        c.recomputeAcceleration(p_.gravity);
        c.speedsRef() = uHalf + 0.5*h*c.acceleration();
        // the next sub-step's scan, while the chain is in cache
        if (impulsive) scanChain(k);
    }

    if (impulsive && (!chains_.empty() || exchange_))
    {
        // impacts at the new configuration: the candidates' margin covers
        // the drift just made
        // only contacts that can touch now (within the resting envelope,
        // or closing into it within a hundredth of the step) need rows
        const double endGap = slop + 0.02*h*vMaxStep_ + touch;
        // and those the next sub-step will search for at this same
        // configuration, if nothing changes the chains or walls before it:
        // each pair within the gaps of a step as long, each chain's fastest
        // point a twentieth and g h faster (a chain faster still, and the
        // next sub-step searches again), so that it takes these contacts
        // and their rows instead of finding and building them again
        // (every contact within the larger gaps has its rows; only those
        // within endGap pass to the impacts below)
        const double gapEnd = std::min(endGap, detectionGap(h, vMaxStep_));
        // (not while the lists go unused, but for a trial now and then)
        const bool ahead = !chains_.empty() && !exchange_
         && (unused_ < 2 || stats_.totalSteps % 64 == 0);
        if (ahead)
        {
            const double g = p_.gravity.norm();
            double most = 0.5*gapEnd;
            for (size_t k = 0; k < chains_.size(); ++k)
            {
                nextGrow_[k] = std::max
                (
                    0.5*gapEnd, pairGrowth(hNominal, 1.05, chainSpeed_[k] + g*hNominal)
                );
                most = std::max(most, nextGrow_[k]);
            }
            nextWallHalf_ = std::max(0.5*gapEnd, pairGrowth(hNominal, 1.05, maxWallSpeed()));
            double d2;
            scannedMax(d2);
            findCandidates(most + std::max(most, nextWallHalf_), d2);
            growSegments(nextGrow_);
        }
        if (chains_.empty()) contacts_.clear();
        else if (ahead) narrowPhase(gapEnd, contacts_, segGrow_.data(), nextWallHalf_);
        else narrowPhase(gapEnd, contacts_);
        std::vector<Contact>& touching = touchScratch_;
        touching.clear();
        buildRows(contacts_);
        auto touches = [&](const Contact& c)
        {
            const bool impact = c.gap <= touch + std::max(0.0, -c.vn0)*0.01*h;
            if (!(impact || resting(c.gap, c.vn0))) return false;
            // (a wall contact behind a face only if the search within endGap
            // finds it: it is found by its distance from the face, not its
            // depth, and the search for the next sub-step reached farther)
            return !(ahead && c.cb < 0 && !wallKept(c, gapEnd));
        };
        // all of them touch (a bed at rest): the list stays as it is, for
        // the impacts and the next sub-step alike, without a copy of a
        // million contacts (whose impulses the next sub-step sets anew)
        // (each taken with target and lower bound 0, in the same pass; each
        // contact tested once: those before the first that does not touch
        // are taken as they are)
        size_t first = 0;
        for (; first < contacts_.size() && touches(contacts_[first]); ++first)
        {
            contacts_[first].target = 0;
            contacts_[first].lo = 0;
        }
        allTouch_ = (first == contacts_.size());
        if (!allTouch_)
        {
            touching.assign(contacts_.begin(), contacts_.begin() + long(first));
            for (size_t k = first + 1; k < contacts_.size(); ++k)
            {
                if (!touches(contacts_[k])) continue;
                touching.push_back(contacts_[k]);
                touching.back().target = 0;
                touching.back().lo = 0;
            }
            contacts_.swap(touching);
            // (the whole list, for the next sub-step, in touchScratch_ now)
        }
        reuseValid_ = ahead;

        beginShared();
        warmStart(contacts_, impactCache_);
        // all touch (a bed at rest): the rows kept for the next sub-step's
        // first solve, which takes the same contacts at this configuration
        const Rows keep = allTouch_ ? Rows::keep : Rows::build;
        stats_.iterations += solve(contacts_, true, true, keep);

        // Poisson restitution: P_r = e P_c for real impacts. An impact that
        // a speculative contact stopped (its compression impulse split
        // between the two passes, and possibly shared with the chains
        // behind it) leaves at e times its approach speed instead: a
        // separation target of the re-solve, which adds no more impulse
        // than that takes (Newton's law, the same for a two-body impact)
        // A contact deeper than a radius is no impact but an overlap left
        // from before (chains crossed in the plane, say), which the split
        // impulse removes: restituting it, or holding its impulse as a
        // lower bound, would let two opposed contacts of one crossed pair
        // pump each other up (a drum blew up so at 8e4 m/s)
        const double e = p_.contact.restitution;
        const double deepOverlap = 0.9*minDiameter_;
        int nImp = 0;
        beginShared();
        // (in the same pass: the chains in contact marked, as chainsOf
        // does, and the deepest overlap)
        std::vector<char>& mark = chainMark_;
        mark.assign(chains_.size(), 0);
        stats_.maxOverlap = 0;
        for (Contact& c : contacts_)
        {
            mark[size_t(c.ca)] = 1;
            if (c.nB > 0) mark[size_t(c.cb)] = 1;
            stats_.maxOverlap = std::max(stats_.maxOverlap, -c.gap);
            if (c.gap < -deepOverlap)
            {
                c.lo = 0;
                continue;
            }
            if (e > 0 && !specApproach_.empty())
            {
                const auto it = specApproach_.find(c.key);
                if (it != specApproach_.end())
                {
                    c.target = e*it->second;
                    ++nImp;
                    c.lo = c.lambda(0);
                    continue;
                }
            }
            // A contact that carried load at the end of the last step is
            // an enduring contact, not a collision: its approach is load
            // passed on through a pile (or what the iterative solve left
            // of it), and restituting it would make a resting bed of many
            // layers jitter and creep. Only contacts that close anew are
            // impacts
            // (in parallel, a contact of a chain that has just changed
            // processor may have been resolved by another one until now, its
            // memory there: not taken for a new one)
            const double Pc = c.lambda(0);
            const bool handed = exchange_
             && (handedOver_[size_t(c.ca)] || (c.cb >= 0 && handedOver_[size_t(c.cb)]));
            if (e > 0 && c.vn0 < -vRest && Pc > 0 && !handed && !impactCache_.find(c.key))
            {
                const Vec3 d(e*Pc, 0, 0);
                c.lambda += d;
                applyImpulse(c, d);
                ++nImp;
            }
            c.lo = c.lambda(0);
        }
        if (anywhere(nImp > 0))
        {
            stats_.iterations += solve(contacts_, true, false, keep);
            if (nImp > 0) stats_.lastImpactTime = t_;
        }
        store(contacts_, impactCache_, true);

        // the velocity-dependent accelerations follow the impulses, for the
        // chains that took any (the others' stay as the kick left them, so
        // a chain's motion does not depend on contacts elsewhere)
        if (!contacts_.empty() || exchange_)
        {
            markedChains(pseudoChains_);
            if (exchange_)
            {
                // and the shared chains in a contact on another processor
                // (those a serial run's contacts hold: no more)
                sumSharedFlags([&](int k) { return chainMark_[size_t(k)] != 0; });
                std::vector<int>& more = roots_;        // (scratch)
                more.clear();
                for (const int k : sharedList_)
                {
                    if (!chainMark_[size_t(k)] && delta_[deltaOffset_[size_t(k)]] != 0) more.push_back(k);
                }
                mergeInto(pseudoChains_, more);
            }
            for (const int k : pseudoChains_)
            {
                chains_[k].recomputeAcceleration(p_.gravity);
                chainSpeed_[k] = chains_[k].maxPointSpeed();
            }
        }
        scanValid_ = true;

        stats_.nImpacts += nImp;
        stats_.totalImpacts += nImp;
        stats_.nContacts = int(contacts_.size());
    }
    ++stats_.totalSteps;
    ++stats_.nSubsteps;
    return h;
}


void ChainSystem::update()
{
    if (indexDirty_)
    {
        indexSegments();
        indexDirty_ = false;
    }
    if (dirty_)
    {
        const double h0 = stats_.h;
        stats_.h = 0;               // no history increment on a re-evaluation
        computeAccelerations();
        stats_.h = h0;
        dirty_ = false;
    }
}


void ChainSystem::beginStepStatistics()
{
    // (nContacts, maxOverlap and h are the last sub-step's, set by it)
    stats_.nImpacts = 0;
    stats_.iterations = 0;
    stats_.contactSweeps = 0;
    stats_.nSubsteps = 0;
    stats_.shortened = false;
    stats_.solves = 0;
    stats_.cappedSolves = 0;
    stats_.maxLastChange = 0;
    stats_.recoverySolves = 0;
    stats_.cappedRecoverySolves = 0;
    stats_.maxRecoveryChange = 0;
}


double ChainSystem::stepToImpact(double h)
{
    cutsLeft_ = std::max(p_.maxImpactCuts, 1);
    beginStepStatistics();
    return substep(h);
}


void ChainSystem::step(double h)
{
    // the sub-steps are taken from what is left of h, not from the clock:
    // (t + h) - t differs from h in its last bits by the value of t, so a
    // run restarted from a written time (whose t is rounded differently)
    // would take other sub-steps
    const double tn = t_ + h;
    cutsLeft_ = p_.maxImpactCuts;
    beginStepStatistics();
    double left = h;
    while (left > 1e-12*h)
    {
        left -= substep(left);
    }
    t_ = tn;
    vDetect_ = 0;
}


void ChainSystem::advance(double dt)
{
    dirty_ = true;                       // loads may have changed
    const double tEnd = t_ + dt;
    double left = dt;                    // durations, not clock times (step)
    while (left > 1e-12*dt)
    {
        double h = std::min(stableTimeStep(), left);
        // do not leave a sliver for the last step
        if (left - h < 0.01*h) h = left;
        step(h);
        left -= h;
    }
    t_ = tEnd;
}


// * * * * * * * * * * * * * * * * Diagnostics * * * * * * * * * * * * * * * //

double ChainSystem::kineticEnergy() const
{
    double E = 0;
    for (const Chain& c : chains_) E += c.kineticEnergy();
    return E;
}


double ChainSystem::potentialEnergy() const
{
    double E = 0;
    for (const Chain& c : chains_) E += c.potentialEnergy(p_.gravity);
    return E;
}


Vec3 ChainSystem::linearMomentum() const
{
    Vec3 p = Vec3::Zero();
    for (const Chain& c : chains_) p += c.linearMomentum();
    return p;
}


std::vector<std::vector<int>> ChainSystem::contactCounts() const
{
    std::vector<std::vector<int>> n(chains_.size());
    for (size_t k = 0; k < chains_.size(); ++k) n[k].assign(chains_[k].nSegments(), 0);
    if (!model_->impulsive())
    {
        for (const SoftContact& c : softContacts_)
        {
            const auto& oa = owner_[c.a];
            ++n[size_t(oa.first)][size_t(oa.second)];
            if (!c.wall)
            {
                const auto& ob = owner_[c.b];
                ++n[size_t(ob.first)][size_t(ob.second)];
            }
        }
        return n;
    }
    for (const Contact& c : contacts_)
    {
        ++n[c.ca][c.sa];
        if (c.cb >= 0) ++n[c.cb][c.sb];
    }
    return n;
}


std::vector<std::vector<double>> ChainSystem::contactWork() const
{
    std::vector<std::vector<double>> w(chains_.size());
    for (size_t k = 0; k < chains_.size(); ++k)
    {
        const int n = chains_[k].nSegments();
        w[k].assign(n, 0.0);
        if (segWork_.size() != owner_.size() || k >= chainFirst_.size()) continue;
        for (int i = 0; i < n; ++i) w[k][i] = segWork_[size_t(chainFirst_[k] + i)];
    }
    return w;
}


double ChainSystem::maxJointError() const
{
    double e = 0;
    for (const Chain& c : chains_) e = std::max(e, c.jointError());
    return e;
}

} // namespace chainCore
