/*---------------------------------------------------------------------------*\
  chainFoam: solidsFractionSeries
\*---------------------------------------------------------------------------*/

#include "solidsFractionSeries.H"
#include "chainCloud.H"
#include "addToRunTimeSelectionTable.H"

namespace Foam
{
namespace chainCloudFunctions
{
    defineTypeNameAndDebug(solidsFractionSeries, 0);
    addToRunTimeSelectionTable(chainCloudFunction, solidsFractionSeries, dictionary);
}
}


Foam::chainCloudFunctions::solidsFractionSeries::solidsFractionSeries
(
    const dictionary& dict,
    chainCloud& owner,
    const word& name
)
:
    chainCloudFunction(dict, owner, name),
    interval_(dict.getCheck<scalar>("interval", scalarMinMax::ge(0))),
    startTime_(dict.getOrDefault<scalar>("startTime", 0)),
    next_(max(startTime_, owner.mesh().time().value()))
{
    if (!owner.coupled())
    {
        FatalIOErrorInFunction(dict)
            << "Cloud function " << name << " (solidsFractionSeries) needs a "
            << "coupled solver (chainPimpleFoam): the solids fraction is the "
            << "coupling's" << exit(FatalIOError);
    }
}


void Foam::chainCloudFunctions::solidsFractionSeries::postEvolve()
{
    const Time& rt = owner_.mesh().time();
    const scalar t = rt.value();
    if (t < next_ - 0.5*rt.deltaTValue()) return;
    while (next_ <= t + 0.5*rt.deltaTValue()) next_ += max(interval_, rt.deltaTValue());

    List<scalarList> a(Pstream::nProcs());
    a[Pstream::myProcNo()] = owner_.theta().primitiveField();
    Pstream::gatherList(a);
    if (!file_.valid())
    {
        List<pointField> c(Pstream::nProcs());
        c[Pstream::myProcNo()] = owner_.mesh().C().primitiveField();
        Pstream::gatherList(c);
        if (Pstream::master())
        {
            mkDir(outputDir());
            OFstream cells(outputDir()/"cells.dat");
            cells << "# cell centres x y z, in the order of alpha.dat's columns" << nl;
            for (const pointField& pf : c)
            {
                for (const point& x : pf)
                {
                    cells << x.x() << ' ' << x.y() << ' ' << x.z() << nl;
                }
            }
            file_.reset(new OFstream(outputDir()/"alpha.dat"));
            file_() << "# time, then the solids volume fraction of every cell"
                << " (order of cells.dat)" << nl;
        }
        else
        {
            file_.reset(new OFstream("/dev/null"));
        }
    }
    if (!Pstream::master()) return;
    OFstream& os = file_();
    os << t;
    for (const scalarList& l : a)
    {
        for (const scalar x : l) os << ' ' << float(x);
    }
    os << nl;
    os.flush();
}

// ************************************************************************* //
