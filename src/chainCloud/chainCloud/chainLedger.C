/*---------------------------------------------------------------------------*\
  chainFoam: chainLedger
\*---------------------------------------------------------------------------*/

#include "chainLedger.H"
#include "Pstream.H"
#include "PstreamReduceOps.H"
#include "OSspecific.H"

Foam::chainLedger::chainLedger
(
    const wordList& injectors,
    const wordList& exitPatches,
    const wordList& reasons
)
:
    injectors_(injectors),
    patches_(exitPatches),
    reasons_(reasons)
{
    for (const word& w : injectors_) injected_.insert(w, entry());
    for (const word& w : patches_) left_.insert(w, entry());
    for (const word& w : reasons_) removed_.insert(w, entry());
}


Foam::chainLedger::entry Foam::chainLedger::sum
(
    const HashTable<entry>& t,
    const word& key
)
{
    entry e;
    if (key.empty())
    {
        forAllConstIters(t, it) { e.n += it().n; e.m += it().m; }
    }
    else if (t.found(key))
    {
        e = t[key];
    }
    reduce(e.n, sumOp<label>());
    reduce(e.m, sumOp<scalar>());
    return e;
}


Foam::chainLedger::entry Foam::chainLedger::totalInitial() const
{
    entry e = initial_;
    reduce(e.n, sumOp<label>());
    reduce(e.m, sumOp<scalar>());
    return e;
}

Foam::chainLedger::entry Foam::chainLedger::totalInjected() const
{ return sum(injected_, word::null); }
Foam::chainLedger::entry Foam::chainLedger::totalLeft() const
{ return sum(left_, word::null); }
Foam::chainLedger::entry Foam::chainLedger::totalRemoved() const
{ return sum(removed_, word::null); }
Foam::chainLedger::entry Foam::chainLedger::injected(const word& k) const
{ return sum(injected_, k); }
Foam::chainLedger::entry Foam::chainLedger::left(const word& k) const
{ return sum(left_, k); }
Foam::chainLedger::entry Foam::chainLedger::removed(const word& k) const
{ return sum(removed_, k); }


Foam::scalar Foam::chainLedger::check
(
    const entry& inDomain,
    const word& cloudName
) const
{
    const entry i0 = totalInitial(), in = totalInjected();
    const entry out = totalLeft(), rm = totalRemoved();
    const label dn = i0.n + in.n - out.n - rm.n - inDomain.n;
    const scalar dm = i0.m + in.m - out.m - rm.m - inDomain.m;
    if (dn != 0)
    {
        FatalErrorInFunction
            << "Chain ledger of cloud " << cloudName << " does not balance: "
            << i0.n << " initial + " << in.n << " injected != "
            << inDomain.n << " in the domain + " << out.n << " left + "
            << rm.n << " removed (difference " << dn << ")"
            << exit(FatalError);
    }
    return dm;
}


void Foam::chainLedger::read
(
    const dictionary& d,
    const word& key,
    HashTable<entry>& t
)
{
    if (!d.found(key)) return;
    const dictionary& s = d.subDict(key);
    for (const word& k : s.toc())
    {
        const Tuple2<label, scalar> v(s.get<Tuple2<label, scalar>>(k));
        entry& e = t(k);
        e.n = v.first();
        e.m = v.second();
    }
}


void Foam::chainLedger::write
(
    dictionary& d,
    const word& key,
    const HashTable<entry>& t
)
{
    dictionary s;
    for (const word& k : t.sortedToc())
    {
        const entry e = sum(t, k);
        s.add(k, Tuple2<label, scalar>(e.n, e.m));
    }
    d.add(key, s);
}


void Foam::chainLedger::readDict(const dictionary& d)
{
    if (!Pstream::master()) return;
    const Tuple2<label, scalar> i0
    (
        d.getOrDefault<Tuple2<label, scalar>>
        (
            "initial", Tuple2<label, scalar>(0, 0)
        )
    );
    initial_.n = i0.first();
    initial_.m = i0.second();
    read(d, "injected", injected_);
    read(d, "left", left_);
    read(d, "removed", removed_);
}


Foam::dictionary Foam::chainLedger::dict() const
{
    dictionary d;
    const entry i0 = totalInitial();
    d.add("initial", Tuple2<label, scalar>(i0.n, i0.m));
    write(d, "injected", injected_);
    write(d, "left", left_);
    write(d, "removed", removed_);
    return d;
}


void Foam::chainLedger::writeRow
(
    const fileName& dir,
    scalar t,
    const entry& inDomain
)
{
    // collective: every processor sums
    List<entry> cols;
    cols.append(totalInitial());
    for (const word& k : injectors_) cols.append(injected(k));
    cols.append(inDomain);
    for (const word& k : patches_) cols.append(left(k));
    for (const word& k : reasons_) cols.append(removed(k));
    const entry i0 = totalInitial(), in = totalInjected();
    const entry out = totalLeft(), rm = totalRemoved();

    if (!Pstream::master()) return;

    if (!file_.valid())
    {
        mkDir(dir);
        file_.reset(new OFstream(dir/"ledger.dat"));
        OFstream& os = file_();
        os  << "# chain ledger: numbers of chains (n_) and their mass in kg"
            << " (m_)" << nl
            << "# balance: initial + injected = inDomain + left + removed;"
            << " massImbalance = the mass difference" << nl
            << "# time n_initial m_initial";
        for (const word& k : injectors_) os << " n_injected_" << k << " m_injected_" << k;
        os  << " n_inDomain m_inDomain";
        for (const word& k : patches_) os << " n_left_" << k << " m_left_" << k;
        for (const word& k : reasons_) os << " n_removed_" << k << " m_removed_" << k;
        os  << " massImbalance" << nl;
    }
    OFstream& os = file_();
    os.precision(12);
    os  << t;
    for (const entry& e : cols) os << ' ' << e.n << ' ' << e.m;
    os  << ' ' << (i0.m + in.m - out.m - rm.m - inDomain.m) << nl;
    os.flush();
}


void Foam::chainLedger::report(Ostream& os, const entry& inDomain) const
{
    const entry i0 = totalInitial(), in = totalInjected();
    const entry out = totalLeft(), rm = totalRemoved();
    os  << "    Ledger: initial " << i0.n << ", injected " << in.n
        << ", in domain " << inDomain.n << " (" << inDomain.m << " kg)"
        << ", left " << out.n << ", removed " << rm.n << endl;
}

// ************************************************************************* //
