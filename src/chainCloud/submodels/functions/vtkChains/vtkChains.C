/*---------------------------------------------------------------------------*\
  chainFoam: vtkChains
\*---------------------------------------------------------------------------*/

#include "vtkChains.H"
#include "chainCloud.H"
#include "addToRunTimeSelectionTable.H"
#include "OSspecific.H"
#include "OFstream.H"
#include "unitConversion.H"

namespace Foam
{
namespace chainCloudFunctions
{
    defineTypeNameAndDebug(vtkChains, 0);
    addToRunTimeSelectionTable(chainCloudFunction, vtkChains, dictionary);
}
}


Foam::chainCloudFunctions::vtkChains::vtkChains
(
    const dictionary& dict,
    chainCloud& owner,
    const word& name
)
:
    chainCloudFunction(dict, owner, name),
    interval_(dict.getCheckOrDefault<scalar>("interval", 0, scalarMinMax::ge(0))),
    nextTime_(-GREAT),
    lastIndex_(-1)
{}


void Foam::chainCloudFunctions::vtkChains::writeFile()
{
    const Time& rt = owner_.mesh().time();
    if (rt.timeIndex() == lastIndex_) return;
    lastIndex_ = rt.timeIndex();

    // this processor's chains
    DynamicList<point> x;
    DynamicList<vector> U, tang;
    DynamicList<scalar> dia, angle, speed;
    DynamicList<label> nNodes, ids, colour;
    for (const chainParcel& p : owner_)
    {
        const chainCore::Chain c = p.makeChain(owner_.dimension());
        const label n = c.nSegments();
        for (label k = 0; k <= n; ++k)
        {
            const chainCore::Vec3 xk =
                k < n ? c.segmentStart(k) : c.segmentEnd(n - 1);
            const label a = max(k - 1, label(0)), b = min(k, n - 1);
            const chainCore::Vec3 v = c.pointVelocity(b, xk);
            const chainCore::Vec3 t = (c.axis(a) + c.axis(b)).normalized();
            x.append(point(xk.x(), xk.y(), xk.z()));
            U.append(vector(v.x(), v.y(), v.z()));
            tang.append(vector(t.x(), t.y(), t.z()));
            dia.append(0.5*(c.segment(a).diameter + c.segment(b).diameter));
            angle.append
            (
                k > 0 && k < n ? radToDeg(c.jointAngle(k - 1)) : 0.0
            );
        }
        const chainCore::Vec3 vc = c.linearMomentum()/c.mass();
        nNodes.append(n + 1);
        ids.append(p.chainId());
        colour.append(p.typeId());
        speed.append(vc.norm());
    }

    // everything to the master
    const label np = Pstream::nProcs(), me = Pstream::myProcNo();
    List<pointField> X(np);
    List<vectorField> UU(np), TT(np);
    List<scalarField> DD(np), AA(np), SS(np);
    List<labelList> NN(np), II(np), CC(np);
    X[me] = x; UU[me] = U; TT[me] = tang; DD[me] = dia; AA[me] = angle;
    SS[me] = speed; NN[me] = nNodes; II[me] = ids; CC[me] = colour;
    Pstream::gatherList(X); Pstream::gatherList(UU); Pstream::gatherList(TT);
    Pstream::gatherList(DD); Pstream::gatherList(AA); Pstream::gatherList(SS);
    Pstream::gatherList(NN); Pstream::gatherList(II); Pstream::gatherList(CC);
    if (!Pstream::master()) return;

    label nPts = 0, nCh = 0;
    for (label q = 0; q < np; ++q) { nPts += X[q].size(); nCh += NN[q].size(); }

    const fileName dir(outputDir());
    mkDir(dir);
    const word file(owner_.name() + "_" + Foam::name(rt.timeIndex()) + ".vtk");
    OFstream os(dir/file);
    os.precision(10);
    os  << "# vtk DataFile Version 3.0" << nl
        << "chainFoam " << owner_.name() << " time " << rt.timeName() << nl
        << "ASCII" << nl << "DATASET POLYDATA" << nl
        << "FIELD FieldData 1" << nl << "TimeValue 1 1 double" << nl
        << rt.value() << nl
        << "POINTS " << nPts << " double" << nl;
    for (label q = 0; q < np; ++q)
    {
        for (const point& p : X[q]) os << p.x() << ' ' << p.y() << ' ' << p.z() << nl;
    }
    os  << "LINES " << nCh << ' ' << nCh + nPts << nl;
    label start = 0;
    for (label q = 0; q < np; ++q)
    {
        for (const label n : NN[q])
        {
            os << n;
            for (label k = 0; k < n; ++k) os << ' ' << start + k;
            os << nl;
            start += n;
        }
    }
    os  << "POINT_DATA " << nPts << nl
        << "VECTORS U double" << nl;
    for (label q = 0; q < np; ++q)
        for (const vector& v : UU[q]) os << v.x() << ' ' << v.y() << ' ' << v.z() << nl;
    os  << "VECTORS tangent double" << nl;
    for (label q = 0; q < np; ++q)
        for (const vector& v : TT[q]) os << v.x() << ' ' << v.y() << ' ' << v.z() << nl;
    os  << "SCALARS diameter double 1" << nl << "LOOKUP_TABLE default" << nl;
    for (label q = 0; q < np; ++q) for (const scalar s : DD[q]) os << s << nl;
    os  << "SCALARS jointAngle double 1" << nl << "LOOKUP_TABLE default" << nl;
    for (label q = 0; q < np; ++q) for (const scalar s : AA[q]) os << s << nl;
    os  << "CELL_DATA " << nCh << nl
        << "SCALARS chainId int 1" << nl << "LOOKUP_TABLE default" << nl;
    for (label q = 0; q < np; ++q) for (const label i : II[q]) os << i << nl;
    os  << "SCALARS colour int 1" << nl << "LOOKUP_TABLE default" << nl;
    for (label q = 0; q < np; ++q) for (const label i : CC[q]) os << i << nl;
    os  << "SCALARS nSegments int 1" << nl << "LOOKUP_TABLE default" << nl;
    for (label q = 0; q < np; ++q) for (const label n : NN[q]) os << n - 1 << nl;
    os  << "SCALARS speed double 1" << nl << "LOOKUP_TABLE default" << nl;
    for (label q = 0; q < np; ++q) for (const scalar s : SS[q]) os << s << nl;

    // the ParaView time series, rewritten with every file
    series_.append(Tuple2<scalar, fileName>(rt.value(), file));
    OFstream ss(dir/(owner_.name() + ".vtk.series"));
    ss.precision(12);
    ss  << "{" << nl << "  \"file-series-version\" : \"1.0\"," << nl
        << "  \"files\" : [" << nl;
    forAll(series_, i)
    {
        ss  << "    { \"name\" : \"" << series_[i].second().c_str()
            << "\", \"time\" : " << series_[i].first() << " }"
            << (i + 1 < series_.size() ? "," : "") << nl;
    }
    ss  << "  ]" << nl << "}" << nl;
}


void Foam::chainCloudFunctions::vtkChains::preEvolve()
{
    if (nextTime_ == -GREAT)
    {
        const Time& rt = owner_.mesh().time();
        nextTime_ = interval_ > 0 ? rt.value() + interval_ : GREAT;
    }
}


void Foam::chainCloudFunctions::vtkChains::postEvolve()
{
    if (interval_ <= 0) return;
    const Time& rt = owner_.mesh().time();
    if (rt.value() < nextTime_ - 0.5*rt.deltaTValue()) return;
    nextTime_ = rt.value() + interval_;
    writeFile();
}


void Foam::chainCloudFunctions::vtkChains::write()
{
    writeFile();
}

// ************************************************************************* //
