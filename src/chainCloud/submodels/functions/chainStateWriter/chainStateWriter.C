/*---------------------------------------------------------------------------*\
  chainFoam: chainStateWriter
\*---------------------------------------------------------------------------*/

#include "chainStateWriter.H"
#include "chainCloud.H"
#include "addToRunTimeSelectionTable.H"
#include "OSspecific.H"
#include "OStringStream.H"

namespace Foam
{
namespace chainCloudFunctions
{
    defineTypeNameAndDebug(chainStateWriter, 0);
    addToRunTimeSelectionTable(chainCloudFunction, chainStateWriter, dictionary);
}
}


Foam::chainCloudFunctions::chainStateWriter::chainStateWriter
(
    const dictionary& dict,
    chainCloud& owner,
    const word& name
)
:
    chainCloudFunction(dict, owner, name),
    all_(!dict.found("chains")),
    ids_(),
    interval_(dict.getCheckOrDefault<scalar>("interval", 0, scalarMinMax::ge(0))),
    nextTime_(-GREAT)
{
    if (!all_) ids_.insert(dict.get<labelList>("chains"));
}


void Foam::chainCloudFunctions::chainStateWriter::sample()
{
    const scalar t = owner_.mesh().time().value();
    const scalar dt = owner_.mesh().time().deltaTValue();
    if (t < nextTime_ - 0.5*dt) return;
    nextTime_ = t + interval_;

    // rows of this processor, ordered by chain id
    List<Tuple2<label, string>> rows;
    for (const chainParcel& p : owner_)
    {
        if (!all_ && !ids_.found(p.chainId())) continue;
        const chainCore::Chain c = p.makeChain(owner_.dimension());
        OStringStream os;
        os.precision(12);
        for (label s = 0; s < c.nSegments(); ++s)
        {
            const chainCore::Vec3 x = c.centre(s), a = c.axis(s);
            const chainCore::Quat& q = c.orientation(s);
            const chainCore::Vec3 v = c.velocity(s), w = c.omega(s);
            os  << t << ' ' << p.chainId() << ' ' << s
                << ' ' << x.x() << ' ' << x.y() << ' ' << x.z()
                << ' ' << a.x() << ' ' << a.y() << ' ' << a.z()
                << ' ' << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z()
                << ' ' << v.x() << ' ' << v.y() << ' ' << v.z()
                << ' ' << w.x() << ' ' << w.y() << ' ' << w.z() << '\n';
        }
        rows.append(Tuple2<label, string>(p.chainId(), os.str()));
    }
    List<List<Tuple2<label, string>>> all(Pstream::nProcs());
    all[Pstream::myProcNo()] = rows;
    Pstream::gatherList(all);

    if (!Pstream::master()) return;
    List<Tuple2<label, string>> merged;
    for (const auto& l : all) merged.append(l);
    Foam::sort(merged);

    if (!file_.valid())
    {
        mkDir(outputDir());
        file_.reset(new OFstream(outputDir()/"chainState.dat"));
        file_() << "# time chainId segment cx cy cz tx ty tz qw qx qy qz"
            << " vx vy vz wx wy wz" << nl;
    }
    for (const auto& r : merged) file_() << r.second().c_str();
    file_().flush();
}


void Foam::chainCloudFunctions::chainStateWriter::preEvolve()
{
    // the state at the start of the run
    if (nextTime_ == -GREAT) sample();
}


void Foam::chainCloudFunctions::chainStateWriter::postEvolve()
{
    sample();
}

// ************************************************************************* //
