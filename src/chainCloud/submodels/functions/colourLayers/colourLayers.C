/*---------------------------------------------------------------------------*\
  chainFoam: colourLayers
\*---------------------------------------------------------------------------*/

#include "colourLayers.H"
#include "chainCloud.H"
#include "addToRunTimeSelectionTable.H"
#include "SortableList.H"

namespace Foam
{
namespace chainCloudFunctions
{
    defineTypeNameAndDebug(colourLayers, 0);
    addToRunTimeSelectionTable(chainCloudFunction, colourLayers, dictionary);
}
}


Foam::chainCloudFunctions::colourLayers::colourLayers
(
    const dictionary& dict,
    chainCloud& owner,
    const word& name
)
:
    chainCloudFunction(dict, owner, name),
    time_(dict.get<scalar>("time")),
    nLayers_(dict.getCheckOrDefault<label>("nLayers", 3, labelMinMax::ge(1))),
    done_(owner.mesh().time().value() >= time_)
{}


void Foam::chainCloudFunctions::colourLayers::postEvolve()
{
    const scalar t = owner_.mesh().time().value();
    if (done_ || t < time_ - 0.5*owner_.mesh().time().deltaTValue()) return;
    done_ = true;

    const vector up = -owner_.g()/max(mag(owner_.g()), VSMALL);
    // heights of every chain on every processor
    List<scalarList> h(Pstream::nProcs());
    DynamicList<scalar> mine;
    for (const chainParcel& p : owner_)
    {
        mine.append(p.massCentre(owner_.dimension()) & up);
    }
    h[Pstream::myProcNo()] = mine;
    Pstream::gatherList(h);
    Pstream::scatterList(h);
    scalarList all;
    for (const scalarList& l : h) all.append(l);
    Foam::sort(all);
    const label n = all.size();
    if (n == 0) return;

    // layer boundaries at equal counts
    scalarList bounds(nLayers_ - 1);
    forAll(bounds, k) bounds[k] = all[min(n - 1, ((k + 1)*n)/nLayers_)];
    label i = 0;
    labelList perLayer(nLayers_, Zero);
    for (chainParcel& p : owner_)
    {
        label layer = 0;
        while (layer < nLayers_ - 1 && mine[i] >= bounds[layer]) ++layer;
        p.typeId() = layer;
        ++perLayer[layer];
        ++i;
    }
    reduce(perLayer, sumOp<labelList>());
    Info<< "Cloud function " << name_ << ": coloured " << n
        << " chains in layers (bottom to top) " << perLayer << endl;
}

// ************************************************************************* //
