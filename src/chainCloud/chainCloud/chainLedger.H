/*---------------------------------------------------------------------------*\
  chainFoam: chainLedger

Class
    Foam::chainLedger

Description
    Where every chain and every kilogram went. After each step
        initial + injected = in domain + left through each patch
                             + removed for each counted reason
    holds exactly in numbers of chains and to round-off in mass; the
    cloud stops with a FatalError if it does not.

    Counters are local to each processor and summed when written. They are
    kept in <time>/uniform/lagrangian/<cloud>/<cloud>Ledger (global totals,
    read by the master only, so that decomposePar/reconstructPar copies do
    not double them) and written each step, one row per step, to
    postProcessing/lagrangian/<cloud>/ledger/<startTime>/ledger.dat.

\*---------------------------------------------------------------------------*/

#ifndef chainLedger_H
#define chainLedger_H

#include "HashTable.H"
#include "OFstream.H"
#include "autoPtr.H"
#include "dictionary.H"
#include "Tuple2.H"

namespace Foam
{

class chainLedger
{
public:

    //- Number of chains and their mass
    struct entry
    {
        label n = 0;
        scalar m = 0;
        void add(scalar mass) { ++n; m += mass; }
    };

private:

    entry initial_;
    HashTable<entry> injected_;     // by injector
    HashTable<entry> left_;         // by patch
    HashTable<entry> removed_;      // by reason
    wordList injectors_, patches_, reasons_;
    autoPtr<OFstream> file_;

    static entry sum(const HashTable<entry>& t, const word& key);
    static void read(const dictionary& d, const word& key, HashTable<entry>& t);
    static void write(dictionary& d, const word& key, const HashTable<entry>& t);

public:

    //- Construct with the names of the columns
    chainLedger
    (
        const wordList& injectors,
        const wordList& exitPatches,
        const wordList& reasons
    );

    void setInitial(label n, scalar m) { initial_.n = n; initial_.m = m; }
    void injected(const word& injector, scalar m) { injected_(injector).add(m); }
    void left(const word& patch, scalar m) { left_(patch).add(m); }
    void removed(const word& reason, scalar m) { removed_(reason).add(m); }

    //- Global totals (reduced over processors)
    entry totalInitial() const;
    entry totalInjected() const;
    entry totalLeft() const;
    entry totalRemoved() const;
    entry injected(const word& injector) const;
    entry left(const word& patch) const;
    entry removed(const word& reason) const;

    //- Check the balance against the chains in the domain (global);
    //  returns the mass imbalance, FatalError on a count imbalance
    scalar check(const entry& inDomain, const word& cloudName) const;

    //- Restart state: global totals in a dictionary (master only)
    void readDict(const dictionary& d);
    dictionary dict() const;

    //- Append one row to the time series (master only)
    void writeRow(const fileName& dir, scalar t, const entry& inDomain);

    //- Short report for the log
    void report(Ostream& os, const entry& inDomain) const;
};

} // End namespace Foam

#endif
