/*---------------------------------------------------------------------------*\
  chainFoam: flexible filamentous particles for OpenFOAM

Application
    chainDEMFoam

Group
    grpLagrangianSolvers

Description
    Pure DEM solver for flexible fibres: advances a chainCloud (chains of
    rigid slender segments with impulse or spring-dashpot contacts, mesh
    walls and flights) without solving the gas. The coupled riser solver
    uses the same cloud.

    Reads constant/g and constant/<cloud>Properties (cloud name from
    -cloud, default chainCloud), and constant/dynamicMeshDict if present
    (a moving mesh: the wall faces move with it and the chains see their
    velocity). The carrier time step (deltaT) is the
    interval at which the chains are tracked, counted and written; the
    chain core sub-steps inside it by its own stable-step criterion.

\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "dynamicFvMesh.H"
#include "chainCloud.H"

int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Pure DEM solver for flexible fibres (chains of rigid segments)."
    );
    argList::addOption("cloud", "name", "Cloud name (default chainCloud)");
    chainCloud::keepFreedMemory();


    #include "setRootCaseLists.H"
    #include "createTime.H"
    #include "createDynamicFvMesh.H"
    #include "readGravitationalAcceleration.H"

    const word cloudName(args.getOrDefault<word>("cloud", "chainCloud"));
    Info<< "\nConstructing chain cloud " << cloudName << endl;
    chainCloud cloud(cloudName, mesh, g.value());

    Info<< "\nStarting time loop\n" << endl;

    while (runTime.run())
    {
        ++runTime;
        Info<< "Time = " << runTime.timeName() << nl << endl;

        // a moving mesh (constant/dynamicMeshDict) moves the walls with it
        mesh.update();

        cloud.evolve();

        runTime.write();

        runTime.printExecutionTime(Info);
    }

    Info<< "End\n" << endl;

    return 0;
}
