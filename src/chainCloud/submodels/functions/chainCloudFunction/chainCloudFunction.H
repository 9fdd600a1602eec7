/*---------------------------------------------------------------------------*\
  chainFoam

Class
    Foam::chainCloudFunction

Description
    Base of the run-time selectable cloud functions, listed under
    cloudFunctions in <cloud>Properties:
    \verbatim
    cloudFunctions
    {
        mixing { type laceyMixing; cellSize 0.02; interval 0.1; }
        probe  { type chainStateWriter; chains (0 1); interval 1e-3; }
        layers { type colourLayers; time 0.5; nLayers 3; }
    }
    \endverbatim
    Output goes to postProcessing/lagrangian/<cloud>/<name>/<startTime>/.

\*---------------------------------------------------------------------------*/

#ifndef chainCloudFunction_H
#define chainCloudFunction_H

#include "dictionary.H"
#include "runTimeSelectionTables.H"
#include "autoPtr.H"
#include "fileName.H"

namespace Foam
{

class chainCloud;

class chainCloudFunction
{
protected:

    chainCloud& owner_;
    const word name_;
    const dictionary dict_;

    //- postProcessing/lagrangian/<cloud>/<name>/<startTime>
    fileName outputDir() const;

public:

    TypeName("chainCloudFunction");

    declareRunTimeSelectionTable
    (
        autoPtr,
        chainCloudFunction,
        dictionary,
        (
            const dictionary& dict,
            chainCloud& owner,
            const word& name
        ),
        (dict, owner, name)
    );

    chainCloudFunction
    (
        const dictionary& dict,
        chainCloud& owner,
        const word& name
    );

    static autoPtr<chainCloudFunction> New
    (
        const dictionary& dict,
        chainCloud& owner,
        const word& name
    );

    virtual ~chainCloudFunction() = default;

    const word& name() const { return name_; }

    //- Before the chains move (after injection)
    virtual void preEvolve() {}

    //- After the chains moved
    virtual void postEvolve() {}

    //- At write times
    virtual void write() {}
};

} // End namespace Foam

#endif
