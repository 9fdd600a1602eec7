/*---------------------------------------------------------------------------*\
  chainFoam: chainCloudFunction
\*---------------------------------------------------------------------------*/

#include "chainCloudFunction.H"
#include "chainCloud.H"

namespace Foam
{
    defineTypeNameAndDebug(chainCloudFunction, 0);
    defineRunTimeSelectionTable(chainCloudFunction, dictionary);
}


Foam::chainCloudFunction::chainCloudFunction
(
    const dictionary& dict,
    chainCloud& owner,
    const word& name
)
:
    owner_(owner),
    name_(name),
    dict_(dict)
{}


Foam::fileName Foam::chainCloudFunction::outputDir() const
{
    return owner_.outputDir(name_);
}


Foam::autoPtr<Foam::chainCloudFunction> Foam::chainCloudFunction::New
(
    const dictionary& dict,
    chainCloud& owner,
    const word& name
)
{
    const word modelType(dict.get<word>("type"));

    Info<< "Selecting chain cloud function " << modelType << " for "
        << name << endl;

    auto cstrIter = dictionaryConstructorTablePtr_->cfind(modelType);

    if (!cstrIter.found())
    {
        FatalIOErrorInLookup
        (
            dict,
            "chain cloud function",
            modelType,
            *dictionaryConstructorTablePtr_
        ) << exit(FatalIOError);
    }

    return autoPtr<chainCloudFunction>(cstrIter()(dict, owner, name));
}

// ************************************************************************* //
