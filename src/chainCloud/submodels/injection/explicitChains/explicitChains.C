/*---------------------------------------------------------------------------*\
  chainFoam: explicitChains
\*---------------------------------------------------------------------------*/

#include "explicitChains.H"
#include "chainCloud.H"
#include "addToRunTimeSelectionTable.H"
#include "IFstream.H"

namespace Foam
{
namespace chainInjectionModels
{
    defineTypeNameAndDebug(explicitChains, 0);
    addToRunTimeSelectionTable(chainInjectionModel, explicitChains, dictionary);
}
}

using namespace chainCore;


Foam::chainInjectionModels::explicitChains::explicitChains
(
    const dictionary& dict,
    chainCloud& owner,
    const word& name
)
:
    chainInjectionModel(dict, owner, name),
    done_(false)
{
    if (dict.found("file"))
    {
        const Time& rt = owner.mesh().time();
        fileName f(dict.get<fileName>("file"));
        f.expand();
        if (!f.isAbsolute())
        {
            // processor runs read the undecomposed case's constant/
            f = (Pstream::parRun() ? rt.path()/".."/"constant" : rt.path()/"constant")/f;
        }
        IFstream is(f);
        if (!is.good())
        {
            FatalIOErrorInFunction(dict)
                << "Entry 'file' of injection model " << name
                << ": cannot read " << f << exit(FatalIOError);
        }
        dictionary fd(is);
        chains_ = fd.get<List<dictionary>>("chains");
        source_ = f;
    }
    else
    {
        chains_ = dict.get<List<dictionary>>("chains");
        source_ = dict.name();
    }
    forAll(chains_, i)
    {
        const dictionary& d = chains_[i];
        const List<vector> axes(d.get<List<vector>>("axes"));
        if (axes.size() != nSegments_)
        {
            FatalIOErrorInFunction(d)
                << "Chain " << i << " in " << source_ << ": entry 'axes' has "
                << axes.size() << " vectors, nSegments is " << nSegments_
                << exit(FatalIOError);
        }
        for (const vector& a : axes)
        {
            if (mag(a) < SMALL || (owner.twoD() && mag(a.z()) > SMALL*mag(a)))
            {
                FatalIOErrorInFunction(d)
                    << "Chain " << i << " in " << source_ << ": axis " << a
                    << " must be non-zero"
                    << (owner.twoD() ? " and in the xy-plane (2D case)" : "")
                    << exit(FatalIOError);
            }
        }
    }
    Info<< "    " << chains_.size() << " chains from " << source_ << endl;
}


void Foam::chainInjectionModels::explicitChains::inject(scalar t0, scalar t1)
{
    if (done_ || t1 < SOI_) return;
    done_ = true;

    forAll(chains_, i)
    {
        const dictionary& d = chains_[i];
        const vector s(d.get<vector>("start"));
        const List<vector> axes(d.get<List<vector>>("axes"));
        std::vector<Vec3> ax;
        for (const vector& a : axes) ax.push_back(Vec3(a.x(), a.y(), a.z()).normalized());
        SegmentProperties sp;
        sp.length = length_;
        sp.diameter = diameter_;
        sp.density = density_;
        Chain c = Chain::uniform(owner_.dimension(), nSegments_, sp);
        JointProperties jp;
        jp.stiffness = stiffness_;
        jp.damping = damping_;
        c.setAllJoints(jp);
        c.setAxes(Vec3(s.x(), s.y(), owner_.twoD() ? owner_.zMid() : s.z()), ax);
        const vector U(d.getOrDefault<vector>("U", Zero));
        const vector w(d.getOrDefault<vector>("omega", Zero));
        c.setRigidVelocity(Vec3(U.x(), U.y(), U.z()), Vec3(w.x(), w.y(), w.z()));
        const label type = d.getOrDefault<label>("typeId", typeId_);
        // a chain across a wall or boundary is an error naming the point
        point x;
        const label k = pointOutside(c, x);
        if (k >= 0)
        {
            FatalIOErrorInFunction(d)
                << "Chain " << i << " in " << source_ << ": segment " << k
                << " reaches " << x << ", which lies outside the mesh (across"
                << " a wall or boundary)" << exit(FatalIOError);
        }
        if (!owner_.addChain(c, type, name_))
        {
            FatalIOErrorInFunction(d)
                << "Chain " << i << " in " << source_ << ": its mass centre "
                << "lies outside the mesh" << exit(FatalIOError);
        }
    }
}

// ************************************************************************* //
