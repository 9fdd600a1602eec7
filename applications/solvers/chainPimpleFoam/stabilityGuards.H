/*---------------------------------------------------------------------------*\
  chainFoam: chainPimpleFoam

Description
    Stability guards of the gas (the chains' own guard is the cloud's
    maxSubSteps, chainCloudProperties):
      - Courant number: CoNum (CourantNo.H, the last step) above the limit
        stops the run, naming the time, the cell, its position, its gas
        velocity and solids fraction. The limit is maxCoStop (controlDict);
        without it, 10 maxCo with adjustTimeStep (the adjusted step follows
        maxCo: only a step it cannot follow stops) and maxCo for a fixed
        time step when maxCo is given.
      - finite gas: a NaN or Inf in the gas velocity or pressure stops the
        run, naming the time, the field, the cell and its position.

    Included with CHAIN_GUARD_COURANT after CourantNo.H, with
    CHAIN_GUARD_FINITE after the momentum predictor and after every
    pressure corrector (before PIMPLE reads the residuals back: a NaN
    residual would stop it with a message about its solverPerformance
    dictionary instead).

\*---------------------------------------------------------------------------*/

#ifdef CHAIN_GUARD_COURANT
{
    const dictionary& cd = runTime.controlDict();
    scalar CoLimit = GREAT;
    word CoLimitName;
    if (cd.found("maxCoStop"))
    {
        CoLimit = cd.getCheck<scalar>("maxCoStop", scalarMinMax::ge(SMALL));
        CoLimitName = "maxCoStop";
    }
    else if (adjustTimeStep)
    {
        CoLimit = 10*maxCo;
        CoLimitName = "10 maxCo (maxCoStop)";
    }
    else if (cd.found("maxCo"))
    {
        CoLimit = maxCo;
        CoLimitName = "maxCo (fixed time step)";
    }

    if (CoNum > CoLimit && mesh.nInternalFaces())
    {
        const scalarField Co
        (
            0.5*fvc::surfaceSum(mag(phic))().primitiveField()
           /mesh.V().field()*runTime.deltaTValue()
        );
        label celli = findMax(Co);
        const scalar CoLocal = (celli >= 0) ? Co[celli] : -GREAT;
        const bool here = CoLocal >= CoNum*(1 - 1e-12);
        vector x(here ? mesh.C()[celli] : vector::uniform(-GREAT));
        vector u(here ? Uc[celli] : vector::uniform(-GREAT));
        scalar a(here ? alphac[celli] : -GREAT);
        reduce(x, maxOp<vector>());
        reduce(u, maxOp<vector>());
        reduce(a, maxOp<scalar>());
        if (!here) celli = -1;
        reduce(celli, maxOp<label>());
        FatalErrorInFunction
            << "Time " << runTime.timeName() << ": Courant number " << CoNum
            << " (deltaT " << runTime.deltaTValue() << " s) exceeds "
            << CoLimitName << " = " << CoLimit << " (" << cd.name() << ")"
            << nl << "    in cell " << celli << " at " << x << ": gas velocity "
            << u << " m/s, gas fraction " << a << nl
            << "    Reduce deltaT or maxDeltaT, or set adjustTimeStep yes"
            << exit(FatalError);
    }
}
#undef CHAIN_GUARD_COURANT
#endif

#ifdef CHAIN_GUARD_FINITE
{
    auto nonFinite = [&](const word& what, const scalarField& f)
    {
        label bad = -1;
        forAll(f, i)
        {
            if (!std::isfinite(f[i])) { bad = i; break; }
        }
        if (returnReduce(bad >= 0, orOp<bool>()))
        {
            vector x(bad >= 0 ? mesh.C()[bad] : vector::uniform(-GREAT));
            reduce(x, maxOp<vector>());
            reduce(bad, maxOp<label>());
            FatalErrorInFunction
                << "Time " << runTime.timeName() << ": the gas " << what
                << " is not finite (NaN or Inf) in cell " << bad << " at " << x
                << nl << "    Courant number " << CoNum << ", solids in the "
                << "domain: " << returnReduce(cloud.size(), sumOp<label>())
                << " chains" << nl << "    Check the boundary conditions, "
                << "the schemes and deltaT" << exit(FatalError);
        }
    };
    // |U|^2 is NaN or Inf where a component is
    nonFinite(Uc.name(), magSqr(Uc.primitiveField()));
    nonFinite(p.name(), p.primitiveField());
}
#undef CHAIN_GUARD_FINITE
#endif

// ************************************************************************* //
