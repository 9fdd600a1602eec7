/*---------------------------------------------------------------------------*\
  chainCore

Class
    chainCore::BroadPhase

Description
    Uniform-grid spatial hash for candidate pairs: items (segment centres)
    are counting-sorted into hash buckets of cubic cells of side h, and each
    item visits the buckets of its own and its 3^d - 1 neighbour cells.
    With h >= the largest interaction distance of two centres, every pair
    within range is found; building and querying cost O(n) for bounded
    density, with no tree and no allocation after the first call.

    Faces (walls) are inserted into every cell their bounds (grown by h)
    overlap, so an item only needs its own cell to find them. Faces that
    would fill more than maxFaceCells cells (a wall much larger than the
    segments) are kept in a short list that every item visits instead.

\*---------------------------------------------------------------------------*/
#ifndef chainCore_BroadPhase_H
#define chainCore_BroadPhase_H

#include "Types.H"
#include <algorithm>
#include <cmath>
#include <vector>

namespace chainCore
{

class BroadPhase
{
public:

    //- Sort the items at x into cells of side h
    void build(const std::vector<Vec3>& x, double h, Dimension dim);

    //- Call f(i, j) once for every i < j in neighbouring cells
    template<class F>
    void forEachPair(F&& f) const;

    //- The same sort with a reach r and a tag per item, kept with the
    //  positions in cell order for forEachNear
    void build
    (
        const std::vector<Vec3>& x, double h, Dimension dim,
        const std::vector<double>& reach, const std::vector<uint32_t>& tag
    );

    //- Call f(i, j, tag_i, tag_j) once for every i < j in neighbouring
    //  cells with |x_i - x_j| <= r_i + r_j + gap (build with reaches).
    //  Positions, reaches and tags are read in cell order, so the search
    //  streams through memory whatever the order of the items (the pairs
    //  forEachPair would give and a distance test keep)
    template<class F>
    void forEachNear(double gap, F&& f) const;

    //- Insert faces given by their bounds into the face grid (same h)
    void buildFaces(const std::vector<Vec3>& lo, const std::vector<Vec3>& hi);

    //- Call f(face) for faces whose grown bounds contain x's cell
    template<class F>
    void forEachFace(const Vec3& x, F&& f) const;

    size_t nBuckets() const { return start_.size() - 1; }

private:

    struct Cell { long ix, iy, iz; };

    Cell cellOf(const Vec3& x) const
    {
        return { long(std::floor(x.x()*inv_)), long(std::floor(x.y()*inv_)),
                 dim_ == Dimension::two ? 0L : long(std::floor(x.z()*inv_)) };
    }
    size_t bucket(long ix, long iy, long iz, size_t mask) const
    {
        // row-major cell number folded into the table: neighbours along x
        // share cache lines, and each row of cells is contiguous
        const uint64_t h =
            uint64_t(ix) + uint64_t(iy)*2654435761ULL + uint64_t(iz)*40503ULL*2654435761ULL;
        return size_t(h ^ (h >> 32)) & mask;
    }

    Dimension dim_ = Dimension::three;
    double inv_ = 1;
    size_t mask_ = 0;
    std::vector<uint32_t> start_, item_, itemBucket_;
    std::vector<Cell> itemCell_, slotCell_;     // by item, by slot
    // by slot (build with reaches): position, reach, tag
    std::vector<Vec3> slotX_;
    std::vector<double> slotReach_;
    std::vector<uint32_t> slotTag_;

    //- f(slot_s, slot_k) once for every pair of items in neighbouring
    //  cells, s < k (slots in cell order: the items' order is the
    //  callers')
    template<class F>
    void forEachSlotPair(F&& f) const;

    size_t fmask_ = 0;
    std::vector<uint32_t> fstart_, fitem_, fbig_;
    static constexpr size_t maxFaceCells = 256;
};


template<class F>
void BroadPhase::forEachSlotPair(F&& f) const
{
    const int nz = (dim_ == Dimension::two) ? 0 : 1;
    const size_t n = item_.size();
    size_t seen[27];
    // items in bucket order: the neighbours' buckets are then mostly warm
    for (size_t slot = 0; slot < n; ++slot)
    {
        const Cell c = slotCell_[slot];
        int nseen = 0;
        for (long dz = -nz; dz <= nz; ++dz)
        for (long dy = -1; dy <= 1; ++dy)
        for (long dx = -1; dx <= 1; ++dx)
        {
            const size_t b = bucket(c.ix + dx, c.iy + dy, c.iz + dz, mask_);
            bool dup = false;
            for (int k = 0; k < nseen; ++k) if (seen[k] == b) { dup = true; break; }
            if (dup) continue;
            seen[nseen++] = b;
            // the pair from the lower slot: a bucket wholly below this slot
            // is skipped, not tested item by item (half the visits, which
            // a test of the items' order rejected one by one)
            const size_t end = start_[b + 1];
            for (size_t k = std::max(size_t(start_[b]), slot + 1); k < end; ++k) f(slot, k);
        }
    }
}


template<class F>
void BroadPhase::forEachPair(F&& f) const
{
    forEachSlotPair
    (
        [&](size_t s, size_t k)
        {
            const uint32_t i = item_[s], j = item_[k];
            if (i < j) f(i, j);
            else f(j, i);
        }
    );
}


template<class F>
void BroadPhase::forEachNear(double gap, F&& f) const
{
    forEachSlotPair
    (
        [&](size_t s, size_t k)
        {
            const double r = slotReach_[s] + slotReach_[k] + gap;
            if ((slotX_[s] - slotX_[k]).squaredNorm() <= r*r)
            {
                const uint32_t i = item_[s], j = item_[k];
                if (i < j) f(i, j, slotTag_[s], slotTag_[k]);
                else f(j, i, slotTag_[k], slotTag_[s]);
            }
        }
    );
}


template<class F>
void BroadPhase::forEachFace(const Vec3& x, F&& f) const
{
    for (const uint32_t k : fbig_) f(k);
    if (fitem_.empty()) return;
    const Cell c = cellOf(x);
    const size_t b = bucket(c.ix, c.iy, c.iz, fmask_);
    for (uint32_t k = fstart_[b]; k < fstart_[b + 1]; ++k) f(fitem_[k]);
}

} // namespace chainCore

#endif
