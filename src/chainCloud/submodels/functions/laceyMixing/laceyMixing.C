/*---------------------------------------------------------------------------*\
  chainFoam: laceyMixing
\*---------------------------------------------------------------------------*/

#include "laceyMixing.H"
#include "chainCloud.H"
#include "addToRunTimeSelectionTable.H"
#include "OSspecific.H"

namespace Foam
{
namespace chainCloudFunctions
{
    defineTypeNameAndDebug(laceyMixing, 0);
    addToRunTimeSelectionTable(chainCloudFunction, laceyMixing, dictionary);
}
}


Foam::chainCloudFunctions::laceyMixing::laceyMixing
(
    const dictionary& dict,
    chainCloud& owner,
    const word& name
)
:
    chainCloudFunction(dict, owner, name),
    cellSize_(dict.getCheck<scalar>("cellSize", scalarMinMax::ge(SMALL))),
    minPerCell_(dict.getCheckOrDefault<label>("minPerCell", 10, labelMinMax::ge(2))),
    bySegments_(true),
    interval_(dict.getCheckOrDefault<scalar>("interval", 0, scalarMinMax::ge(0))),
    startTime_(dict.getOrDefault<scalar>("startTime", 0)),
    maxFitM_(dict.getCheckOrDefault<scalar>("maxFitM", 0.9, scalarMinMax(0.1, 0.999))),
    nColours_(dict.getCheckOrDefault<label>("nColours", 3, labelMinMax::ge(2))),
    nextTime_(-GREAT)
{
    const word s(dict.getOrDefault<word>("sample", "segments"));
    if (s == "chains") bySegments_ = false;
    else if (s != "segments")
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'sample' of " << name << ": unknown '" << s
            << "'; valid: 2(segments chains)" << exit(FatalIOError);
    }
}


Foam::scalar Foam::chainCloudFunctions::laceyMixing::index
(
    scalarList& Mc,
    label& nCells,
    label& nSamples
) const
{
    const boundBox& bb = owner_.mesh().bounds();
    const vector span = bb.span();
    const bool twoD = owner_.twoD();
    const label nx = max(1, label(std::ceil(span.x()/cellSize_)));
    const label ny = max(1, label(std::ceil(span.y()/cellSize_)));
    const label nz = twoD ? 1 : max(1, label(std::ceil(span.z()/cellSize_)));
    const label nC = nColours_;
    labelList counts(nx*ny*nz*nC, Zero);

    auto addSample = [&](const chainCore::Vec3& x, label colour)
    {
        const label i = min(nx - 1, max(label(0), label((x.x() - bb.min().x())/cellSize_)));
        const label j = min(ny - 1, max(label(0), label((x.y() - bb.min().y())/cellSize_)));
        const label k = twoD ? 0
          : min(nz - 1, max(label(0), label((x.z() - bb.min().z())/cellSize_)));
        counts[((k*ny + j)*nx + i)*nC + colour] += 1;
    };

    for (const chainParcel& p : owner_)
    {
        const label colour = min(max(p.typeId(), label(0)), nC - 1);
        // (the chain as the cloud advanced it, not built anew each step)
        std::unique_ptr<chainCore::Chain> made;
        const chainCore::Chain& c = owner_.chainOf(p, made);
        if (bySegments_)
        {
            for (label s = 0; s < c.nSegments(); ++s) addSample(c.centre(s), colour);
        }
        else
        {
            addSample(c.massCentre(), colour);
        }
    }
    reduce(counts, sumOp<labelList>());

    // counted cells
    const label nCellsAll = nx*ny*nz;
    labelList total(nCellsAll, Zero);
    scalarList perColour(nC, Zero);
    label N = 0;
    nCells = 0;
    for (label q = 0; q < nCellsAll; ++q)
    {
        for (label c = 0; c < nC; ++c) total[q] += counts[q*nC + c];
        if (total[q] >= minPerCell_)
        {
            ++nCells;
            N += total[q];
            for (label c = 0; c < nC; ++c) perColour[c] += counts[q*nC + c];
        }
    }
    nSamples = N;
    Mc.setSize(nC);
    Mc = 0;
    if (nCells == 0 || N == 0) return 0;
    const scalar nMean = scalar(N)/nCells;

    scalar Msum = 0;
    label nPresent = 0;
    for (label c = 0; c < nC; ++c)
    {
        const scalar p = perColour[c]/N;
        if (p <= 0 || p >= 1) { Mc[c] = 0; continue; }
        scalar s2 = 0;
        for (label q = 0; q < nCellsAll; ++q)
        {
            if (total[q] < minPerCell_) continue;
            const scalar phi = scalar(counts[q*nC + c])/total[q];
            s2 += total[q]*sqr(phi - p);
        }
        s2 /= N;
        const scalar s02 = p*(1 - p);
        const scalar sr2 = s02/nMean;
        Mc[c] = (s02 - s2)/(s02 - sr2);
        Msum += Mc[c];
        ++nPresent;
    }
    return nPresent ? Msum/nPresent : 0;
}


void Foam::chainCloudFunctions::laceyMixing::postEvolve()
{
    const scalar t = owner_.mesh().time().value();
    const scalar dt = owner_.mesh().time().deltaTValue();
    if (t < nextTime_ - 0.5*dt) return;
    nextTime_ = t + interval_;

    scalarList Mc;
    label nCells = 0, nSamples = 0;
    const scalar M = index(Mc, nCells, nSamples);

    if (t >= startTime_ - 0.5*dt)
    {
        t_.append(t);
        M_.append(M);
    }

    if (Pstream::master())
    {
        if (!file_.valid())
        {
            mkDir(outputDir());
            file_.reset(new OFstream(outputDir()/"lacey.dat"));
            file_() << "# Lacey mixing index: cellSize " << cellSize_
                << " m, minPerCell " << minPerCell_ << ", samples "
                << (bySegments_ ? "segments" : "chains") << nl
                << "# time M";
            for (label c = 0; c < nColours_; ++c) file_() << " M_" << c;
            file_() << " nCells nSamples" << nl;
        }
        OFstream& os = file_();
        os.precision(10);
        os << t << ' ' << M;
        for (const scalar m : Mc) os << ' ' << m;
        os << ' ' << nCells << ' ' << nSamples << nl;
        os.flush();
    }
    Info<< "    Lacey mixing index " << M << " (" << nCells << " cells, "
        << nSamples << " samples)" << endl;
}


void Foam::chainCloudFunctions::laceyMixing::writeRate() const
{
    // fit ln(1 - M) = a - k (t - t0) on M < maxFitM
    if (t_.empty()) return;
    const scalar t0 = t_[0];
    scalar S = 0, Sx = 0, Sy = 0, Sxx = 0, Sxy = 0;
    label n = 0;
    forAll(t_, i)
    {
        if (M_[i] >= maxFitM_) break;
        const scalar x = t_[i] - t0;
        const scalar y = std::log(max(1 - M_[i], SMALL));
        S += 1; Sx += x; Sy += y; Sxx += x*x; Sxy += x*y;
        ++n;
    }
    scalar k = 0, M0 = M_[0];
    if (n >= 2 && S*Sxx - Sx*Sx > 0)
    {
        const scalar slope = (S*Sxy - Sx*Sy)/(S*Sxx - Sx*Sx);
        const scalar a = (Sy - slope*Sx)/S;
        k = -slope;
        M0 = 1 - std::exp(a);
    }
    if (Pstream::master())
    {
        mkDir(outputDir());
        OFstream os(outputDir()/"mixingRate.dat");
        os  << "# fit M(t) = 1 - (1 - M0) exp(-k (t - t0)) on M < " << maxFitM_
            << nl << "# k[1/s] M0 t0[s] nPoints tLast[s] MLast" << nl
            << k << ' ' << M0 << ' ' << t0 << ' ' << n << ' '
            << t_.last() << ' ' << M_.last() << nl;
    }
    Info<< "    Mixing rate k = " << k << " 1/s (" << n << " points from t = "
        << t0 << ")" << endl;
}


void Foam::chainCloudFunctions::laceyMixing::write()
{
    writeRate();
}

// ************************************************************************* //
