/*---------------------------------------------------------------------------*\
  chainFoam: chainForceModel
\*---------------------------------------------------------------------------*/

#include "chainForceModel.H"
#include "chainCloud.H"

namespace Foam
{
    defineTypeNameAndDebug(chainForceModel, 0);
    defineRunTimeSelectionTable(chainForceModel, dictionary);
}


Foam::chainForceModel::chainForceModel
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


Foam::autoPtr<Foam::chainForceModel> Foam::chainForceModel::New
(
    const dictionary& dict,
    chainCloud& owner,
    const word& name
)
{
    const word modelType(dict.get<word>("type"));

    Info<< "Selecting chain force model " << modelType << " for " << name
        << endl;

    auto cstrIter = dictionaryConstructorTablePtr_->cfind(modelType);

    if (!cstrIter.found())
    {
        FatalIOErrorInLookup
        (
            dict,
            "chain force model",
            modelType,
            *dictionaryConstructorTablePtr_
        ) << exit(FatalIOError);
    }

    return autoPtr<chainForceModel>(cstrIter()(dict, owner, name));
}

// ************************************************************************* //
