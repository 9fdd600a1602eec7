/*---------------------------------------------------------------------------*\
  chainFoam: flexible filamentous particles for OpenFOAM

Application
    chainPimpleFoam

Group
    grpLagrangianSolvers

Description
    Transient incompressible PIMPLE solver for a gas two-way coupled with a
    chainCloud of flexible fibres (CFD-DEM): the gas equations are volume
    fraction weighted (those of OpenFOAM's DPMFoam, reused from its source),
    the fibres are chains of rigid slender segments advanced by the chain
    core in sub-steps inside each gas step.

    Each time step:
      1. the chains are advanced by Dt (forceModels: drag on every segment
         from the gas seen at its Gauss points, pressure gradient), their
         reaction on the gas summed per cell over the sub-steps;
      2. the gas fraction alpha.<gas> = max(1 - alpha.<cloud>, floor),
         alpha.<cloud> spreading each segment's volume along its axis;
      3. PIMPLE for the gas, the drag entering semi-implicitly:
         UTrans/(V Dt) - UCoeff/(V Dt) (U - U_old).

    Reads constant/transportProperties (continuousPhase, nu, rho.<phase>),
    constant/turbulenceProperties (laminar by default), constant/g and
    constant/<cloud>Properties (-cloud, default chainCloud). Adjustable time
    step with maxCo (controlDict), function objects, -parallel and restart
    as every OpenFOAM solver.

\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "clockTime.H"
#include "singlePhaseTransportModel.H"
#include "PhaseIncompressibleTurbulenceModel.H"
#include "pimpleControl.H"
#include "chainCloud.H"

int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Transient PIMPLE solver for a gas two-way coupled with a cloud of"
        " flexible fibres (chains of rigid slender segments)."
    );
    argList::addOption("cloud", "name", "Cloud name (default chainCloud)");
    chainCloud::keepFreedMemory();

    #include "postProcess.H"

    #include "addCheckCaseOptions.H"
    #include "setRootCaseLists.H"
    #include "createTime.H"
    #include "createMesh.H"
    #include "createControl.H"
    #include "createTimeControls.H"
    #include "createFields.H"
    #include "initContinuityErrs.H"

    // wall-clock split of the steps: gas (transport, PIMPLE), chains (the
    // chain core's sub-steps) and coupling (the rest of the cloud's evolve:
    // gas sampled at the segments, forces, halo; the gas fraction and the
    // momentum source)
    clockTime splitClock;
    scalar tGas = 0, tChains = 0, tCoupling = 0;

    Info<< "\nStarting time loop\n" << endl;

    while (runTime.run())
    {
        #include "readTimeControls.H"
        #include "lagrangian/DPMFoam/CourantNo.H"
        #define CHAIN_GUARD_COURANT
        #include "stabilityGuards.H"
        #include "setDeltaT.H"

        ++runTime;

        Info<< "Time = " << runTime.timeName() << nl << endl;

        splitClock.timeIncrement();
        continuousPhaseTransport.correct();
        muc = rhoc*continuousPhaseTransport.nu();
        tGas += splitClock.timeIncrement();

        Info<< "Evolving " << cloud.name() << endl;
        cloud.evolve();
        {
            const scalar tEvolve = splitClock.timeIncrement();
            tChains += cloud.coreTime();
            tCoupling += max(tEvolve - cloud.coreTime(), scalar(0));
        }

        // gas fraction from the segments' volume
        alphac = max(1.0 - cloud.theta(), cloud.alphacMin());
        alphac.correctBoundaryConditions();
        if (initialBedFromFirstStep && runTime.timeIndex() == 1)
        {
            alphac.oldTime() == alphac;
        }
        alphacf = fvc::interpolate(alphac);
        alphaPhic = alphacf*phic;

        fvVectorMatrix cloudSU(cloud.SU(Uc));
        volVectorField cloudVolSUSu
        (
            IOobject("cloudVolSUSu", runTime.timeName(), mesh),
            mesh,
            dimensionedVector(cloudSU.dimensions()/dimVolume, Zero),
            zeroGradientFvPatchVectorField::typeName
        );
        cloudVolSUSu.primitiveFieldRef() = -cloudSU.source()/mesh.V();
        cloudVolSUSu.correctBoundaryConditions();
        #include "cloudForceOnInlets.H"
        cloudSU.source() = Zero;
        tCoupling += splitClock.timeIncrement();

        // --- Pressure-velocity PIMPLE corrector loop
        while (pimple.loop())
        {
            #include "lagrangian/DPMFoam/UcEqn.H"
            #define CHAIN_GUARD_FINITE
            #include "stabilityGuards.H"

            // --- PISO loop
            while (pimple.correct())
            {
                #include "lagrangian/DPMFoam/pEqn.H"
                #define CHAIN_GUARD_FINITE
                #include "stabilityGuards.H"
            }

            if (pimple.turbCorr())
            {
                continuousPhaseTurbulence->correct();
            }
        }

        tGas += splitClock.timeIncrement();

        runTime.write();

        Info<< "Time split (cumulative, wall clock): gas " << tGas
            << " s, chains " << tChains << " s, coupling " << tCoupling
            << " s" << endl;
        runTime.printExecutionTime(Info);
    }

    Info<< "End\n" << endl;

    return 0;
}

// ************************************************************************* //
