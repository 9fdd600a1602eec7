// Shared helpers of the unit tests
#ifndef chainCore_TestHelpers_H
#define chainCore_TestHelpers_H

#include "chainCore.H"
#include <gtest/gtest.h>
#include <cmath>

namespace testing_chain
{
using namespace chainCore;

inline SegmentProperties rod(double L = 0.01, double d = 5e-4, double rho = 1000)
{
    SegmentProperties s;
    s.length = L;
    s.diameter = d;
    s.density = rho;
    return s;
}

inline SystemParameters params2D(const std::string& model = "impulse")
{
    SystemParameters p;
    p.dim = Dimension::two;
    p.gravity = Vec3(0, -9.81, 0);
    p.contactModel = model;
    p.exactImpactTiming = true;     // the analytic references need exact impact times
    return p;
}

inline bool allFinite(const ChainSystem& s)
{
    for (const Chain& c : s.chains())
    {
        if (!c.speeds().allFinite()) return false;
        for (int i = 0; i < c.nSegments(); ++i)
        {
            if (!c.centre(i).allFinite() || !c.axis(i).allFinite()) return false;
        }
    }
    return true;
}

} // namespace testing_chain

#endif
