/*---------------------------------------------------------------------------*\
  chainFoam: chainParcel input/output
\*---------------------------------------------------------------------------*/

#include "chainParcel.H"
#include "IOstreams.H"
#include "IOField.H"

// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::chainParcel::chainParcel
(
    const polyMesh& mesh,
    Istream& is,
    bool readFields,
    bool newFormat
)
:
    particle(mesh, is, readFields, newFormat),
    chainId_(-1),
    typeId_(0),
    birthTime_(0),
    start_(Zero),
    displacement_(Zero)
{
    if (readFields)
    {
        // The same token stream in ASCII and binary (parallel transfer)
        is  >> chainId_ >> typeId_ >> birthTime_ >> start_ >> displacement_
            >> length_ >> diameter_ >> density_
            >> stiffness_ >> damping_ >> quaternions_ >> speeds_;
    }

    is.check(FUNCTION_NAME);
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

namespace
{
    Foam::word segName(Foam::label k, const char* what)
    {
        return "segment" + Foam::name(k) + what;
    }
    Foam::word jointName(Foam::label k, const char* what)
    {
        return "joint" + Foam::name(k) + what;
    }
}


void Foam::chainParcel::readFields(Cloud<chainParcel>& c)
{
    const bool valid = c.size();

    particle::readFields(c);

    IOField<label> chainId(c.fieldIOobject("chainId", IOobject::MUST_READ), valid);
    c.checkFieldIOobject(c, chainId);
    IOField<label> typeId(c.fieldIOobject("typeId", IOobject::MUST_READ), valid);
    // optional: absent in chains written before it existed (then 0)
    IOField<scalar> birthTime(c.fieldIOobject("birthTime", IOobject::READ_IF_PRESENT), valid);
    c.checkFieldIOobject(c, typeId);
    IOField<label> nSeg(c.fieldIOobject("nSegments", IOobject::MUST_READ), valid);
    c.checkFieldIOobject(c, nSeg);
    IOField<vector> start(c.fieldIOobject("chainStart", IOobject::MUST_READ), valid);
    c.checkFieldIOobject(c, start);
    IOField<vector> U(c.fieldIOobject("U", IOobject::MUST_READ), valid);
    c.checkFieldIOobject(c, U);

    label nMax = nSeg.size() ? max(nSeg) : 0;
    reduce(nMax, maxOp<label>());

    PtrList<IOField<scalar>> L(nMax), D(nMax), rho(nMax), qw(nMax);
    PtrList<IOField<vector>> qv(nMax), w(nMax);
    PtrList<IOField<scalar>> k(max(nMax - 1, 0)), cd(max(nMax - 1, 0));
    auto readS = [&](PtrList<IOField<scalar>>& l, label i, const word& n)
    {
        l.set(i, new IOField<scalar>(c.fieldIOobject(n, IOobject::MUST_READ), valid));
        c.checkFieldIOobject(c, l[i]);
    };
    auto readV = [&](PtrList<IOField<vector>>& l, label i, const word& n)
    {
        l.set(i, new IOField<vector>(c.fieldIOobject(n, IOobject::MUST_READ), valid));
        c.checkFieldIOobject(c, l[i]);
    };
    for (label s = 0; s < nMax; ++s)
    {
        readS(L, s, segName(s, "Length"));
        readS(D, s, segName(s, "Diameter"));
        readS(rho, s, segName(s, "Density"));
        readS(qw, s, segName(s, "Qw"));
        readV(qv, s, segName(s, "Qxyz"));
        readV(w, s, segName(s, "Omega"));
    }
    for (label j = 0; j < nMax - 1; ++j)
    {
        readS(k, j, jointName(j, "Stiffness"));
        readS(cd, j, jointName(j, "Damping"));
    }

    const bool twoD = (c.pMesh().nSolutionD() == 2);
    label i = 0;
    for (chainParcel& p : c)
    {
        const label n = nSeg[i];
        if (n < 1 || n > nMax)
        {
            FatalErrorInFunction
                << "Chain " << chainId[i] << " (entry " << i << ") of cloud "
                << c.name() << " has " << n << " segments in "
                << nSeg.objectPath() << exit(FatalError);
        }
        p.chainId_ = chainId[i];
        p.typeId_ = typeId[i];
        p.birthTime_ = birthTime.size() == c.size() ? birthTime[i] : 0;
        p.start_ = start[i];
        p.length_.setSize(n);
        p.diameter_.setSize(n);
        p.density_.setSize(n);
        p.quaternions_.setSize(4*n);
        p.stiffness_.setSize(n - 1);
        p.damping_.setSize(n - 1);
        p.speeds_.setSize(twoD ? 2 + n : 3 + 3*n);
        p.speeds_[0] = U[i].x();
        p.speeds_[1] = U[i].y();
        if (!twoD) p.speeds_[2] = U[i].z();
        for (label s = 0; s < n; ++s)
        {
            p.length_[s] = L[s][i];
            p.diameter_[s] = D[s][i];
            p.density_[s] = rho[s][i];
            p.quaternions_[4*s] = qw[s][i];
            p.quaternions_[4*s + 1] = qv[s][i].x();
            p.quaternions_[4*s + 2] = qv[s][i].y();
            p.quaternions_[4*s + 3] = qv[s][i].z();
            if (twoD)
            {
                p.speeds_[2 + s] = w[s][i].z();
            }
            else
            {
                p.speeds_[3 + 3*s] = w[s][i].x();
                p.speeds_[4 + 3*s] = w[s][i].y();
                p.speeds_[5 + 3*s] = w[s][i].z();
            }
        }
        for (label j = 0; j < n - 1; ++j)
        {
            p.stiffness_[j] = k[j][i];
            p.damping_[j] = cd[j][i];
        }
        ++i;
    }
}


void Foam::chainParcel::writeFields(const Cloud<chainParcel>& c)
{
    particle::writeFields(c);

    const label np = c.size();
    const bool valid = np;

    IOField<label> chainId(c.fieldIOobject("chainId", IOobject::NO_READ), np);
    IOField<label> typeId(c.fieldIOobject("typeId", IOobject::NO_READ), np);
    IOField<scalar> birthTime(c.fieldIOobject("birthTime", IOobject::NO_READ), np);
    IOField<label> nSeg(c.fieldIOobject("nSegments", IOobject::NO_READ), np);
    IOField<vector> start(c.fieldIOobject("chainStart", IOobject::NO_READ), np);
    IOField<vector> U(c.fieldIOobject("U", IOobject::NO_READ), np);
    IOField<scalar> d(c.fieldIOobject("d", IOobject::NO_READ), np);

    // Largest number of segments over all processors: the same set of
    // fields on every processor; shorter chains repeat their last segment
    label nMax = 0;
    for (const chainParcel& p : c) nMax = max(nMax, p.nSegments());
    reduce(nMax, maxOp<label>());

    auto newS = [&](PtrList<IOField<scalar>>& l, label i, const word& n)
    {
        l.set(i, new IOField<scalar>(c.fieldIOobject(n, IOobject::NO_READ), np));
    };
    auto newV = [&](PtrList<IOField<vector>>& l, label i, const word& n)
    {
        l.set(i, new IOField<vector>(c.fieldIOobject(n, IOobject::NO_READ), np));
    };
    PtrList<IOField<scalar>> L(nMax), D(nMax), rho(nMax), qw(nMax);
    PtrList<IOField<vector>> qv(nMax), w(nMax), nodes(nMax + 1);
    PtrList<IOField<scalar>> k(max(nMax - 1, 0)), cd(max(nMax - 1, 0));
    for (label s = 0; s < nMax; ++s)
    {
        newS(L, s, segName(s, "Length"));
        newS(D, s, segName(s, "Diameter"));
        newS(rho, s, segName(s, "Density"));
        newS(qw, s, segName(s, "Qw"));
        newV(qv, s, segName(s, "Qxyz"));
        newV(w, s, segName(s, "Omega"));
    }
    for (label s = 0; s <= nMax; ++s) newV(nodes, s, "node" + Foam::name(s));
    for (label j = 0; j < nMax - 1; ++j)
    {
        newS(k, j, jointName(j, "Stiffness"));
        newS(cd, j, jointName(j, "Damping"));
    }

    label i = 0;
    for (const chainParcel& p : c)
    {
        const label n = p.nSegments();
        const bool twoD = (p.speeds_.size() == 2 + n);
        chainId[i] = p.chainId_;
        typeId[i] = p.typeId_;
        birthTime[i] = p.birthTime_;
        nSeg[i] = n;
        start[i] = p.start_;
        U[i] = vector(p.speeds_[0], p.speeds_[1], twoD ? 0 : p.speeds_[2]);
        d[i] = p.maxDiameter();
        vector x = p.start_;
        nodes[0][i] = x;
        for (label s = 0; s < nMax; ++s)
        {
            const label t = min(s, n - 1);
            L[s][i] = p.length_[t];
            D[s][i] = p.diameter_[t];
            rho[s][i] = p.density_[t];
            qw[s][i] = p.quaternions_[4*t];
            qv[s][i] = vector
            (
                p.quaternions_[4*t + 1], p.quaternions_[4*t + 2],
                p.quaternions_[4*t + 3]
            );
            w[s][i] = twoD
              ? vector(0, 0, p.speeds_[2 + t])
              : vector(p.speeds_[3 + 3*t], p.speeds_[4 + 3*t], p.speeds_[5 + 3*t]);
            if (s < n)
            {
                const chainCore::Quat q
                (
                    p.quaternions_[4*s], p.quaternions_[4*s + 1],
                    p.quaternions_[4*s + 2], p.quaternions_[4*s + 3]
                );
                const chainCore::Vec3 a = q.normalized()*chainCore::Vec3::UnitX();
                x += p.length_[s]*vector(a.x(), a.y(), a.z());
            }
            nodes[s + 1][i] = x;
        }
        for (label j = 0; j < nMax - 1; ++j)
        {
            const label t = min(j, max(n - 2, label(0)));
            k[j][i] = n > 1 ? p.stiffness_[t] : 0;
            cd[j][i] = n > 1 ? p.damping_[t] : 0;
        }
        ++i;
    }

    chainId.write(valid);
    typeId.write(valid);
    birthTime.write(valid);
    nSeg.write(valid);
    start.write(valid);
    U.write(valid);
    d.write(valid);
    for (auto* l : {&L, &D, &rho, &qw, &k, &cd})
    {
        forAll(*l, s) (*l)[s].write(valid);
    }
    for (auto* l : {&qv, &w, &nodes})
    {
        forAll(*l, s) (*l)[s].write(valid);
    }
}


// * * * * * * * * * * * * * * * IOstream Operators  * * * * * * * * * * * * //

Foam::Ostream& Foam::operator<<(Ostream& os, const chainParcel& p)
{
    os  << static_cast<const particle&>(p)
        << token::SPACE << p.chainId_
        << token::SPACE << p.typeId_
        << token::SPACE << p.birthTime_
        << token::SPACE << p.start_
        << token::SPACE << p.displacement_
        << token::SPACE << p.length_
        << token::SPACE << p.diameter_
        << token::SPACE << p.density_
        << token::SPACE << p.stiffness_
        << token::SPACE << p.damping_
        << token::SPACE << p.quaternions_
        << token::SPACE << p.speeds_;

    os.check(FUNCTION_NAME);
    return os;
}


// ************************************************************************* //
