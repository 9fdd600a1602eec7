// The gas: as DPMFoam's (continuousPhase from transportProperties), the
// cloud: a chainCloud that sees the gas through chainCloud::carrierFields

#include "readGravitationalAcceleration.H"

const word continuousPhaseName
(
    IOdictionary
    (
        IOobject
        (
            "transportProperties",
            runTime.constant(),
            mesh,
            IOobject::MUST_READ
        )
    ).get<word>("continuousPhase")
);

Info<< "Reading field U\n" << endl;
volVectorField Uc
(
    IOobject
    (
        IOobject::groupName("U", continuousPhaseName),
        runTime.timeName(),
        mesh,
        IOobject::MUST_READ,
        IOobject::AUTO_WRITE
    ),
    mesh
);

Info<< "Reading field p\n" << endl;
volScalarField p
(
    IOobject
    (
        "p",
        runTime.timeName(),
        mesh,
        IOobject::MUST_READ,
        IOobject::AUTO_WRITE
    ),
    mesh
);

surfaceScalarField phic
(
    IOobject
    (
        IOobject::groupName("phi", continuousPhaseName),
        runTime.timeName(),
        mesh,
        IOobject::READ_IF_PRESENT,
        IOobject::AUTO_WRITE
    ),
    linearInterpolate(Uc) & mesh.Sf()
);

label pRefCell = 0;
scalar pRefValue = 0.0;
setRefCell(p, pimple.dict(), pRefCell, pRefValue);
mesh.setFluxRequired(p.name());

singlePhaseTransportModel continuousPhaseTransport(Uc, phic);

dimensionedScalar rhocValue
(
    IOobject::groupName("rho", continuousPhaseName),
    dimDensity,
    continuousPhaseTransport
);

volScalarField rhoc
(
    IOobject
    (
        rhocValue.name(),
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::NO_WRITE
    ),
    mesh,
    rhocValue
);

volScalarField muc
(
    IOobject
    (
        IOobject::groupName("mu", continuousPhaseName),
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::NO_WRITE
    ),
    rhoc*continuousPhaseTransport.nu()
);

// the gas fraction: read on restart, otherwise from the chains below
volScalarField alphac
(
    IOobject
    (
        IOobject::groupName("alpha", continuousPhaseName),
        runTime.timeName(),
        mesh,
        IOobject::READ_IF_PRESENT,
        IOobject::AUTO_WRITE
    ),
    mesh,
    dimensionedScalar("one", dimless, 1.0),
    zeroGradientFvPatchScalarField::typeName
);

const word cloudName(args.getOrDefault<word>("cloud", "chainCloud"));
Info<< "\nConstructing chain cloud " << cloudName << endl;
const chainCloud::carrierFields carrier{Uc, rhoc, muc, alphac, p};
chainCloud cloud(cloudName, mesh, g.value(), &carrier);

alphac = max(1.0 - cloud.theta(), cloud.alphacMin());
alphac.correctBoundaryConditions();

// track the old time of alphac from the start: the first step (also after a
// restart) then sees ddt(alpha) from the written value, as a continuous run
alphac.oldTime();

// coupling { placedInitialBed true; } in chainCloudProperties: a run that
// starts from time index 0 without chains and injects a bed in its first step
// (explicitChains, fillRegion) takes those chains as its initial state,
// placed rather than blown in: the first step's ddt(alpha) does not see them
// appear (it would push the gas out of the bed at the bed's volume per time
// step), as in DPMFoam, whose alphac has no old time before the first step.
// Default false: the first step sees the injection (the validated packed and
// fluidised beds settle through it; without it their beds compact for
// seconds, a limit of the impulse solver in deep beds).
const bool initialBedFromFirstStep =
    cloud.dict().subOrEmptyDict("coupling").getOrDefault<bool>("placedInitialBed", false)
 && runTime.timeIndex() == 0 && returnReduce(cloud.size(), sumOp<label>()) == 0;

surfaceScalarField alphacf("alphacf", fvc::interpolate(alphac));

surfaceScalarField alphaPhic
(
    IOobject::groupName("alphaPhi", continuousPhaseName),
    alphacf*phic
);

autoPtr<PhaseIncompressibleTurbulenceModel<singlePhaseTransportModel>>
continuousPhaseTurbulence
(
    PhaseIncompressibleTurbulenceModel<singlePhaseTransportModel>::New
    (
        alphac,
        Uc,
        alphaPhic,
        phic,
        continuousPhaseTransport
    )
);
