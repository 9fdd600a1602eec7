// The whole momentum exchange on the faces where the gas velocity is fixed
// (inlets, the distributor).
//
// The drag enters the gas equation in two parts: the explicit part
// (cloudVolSUSu, in phicForces) and the implicit coefficient K/Dt on the
// diagonal (in rAUc). Inside the domain both act through the pressure
// equation. On a patch with a fixed velocity, constrainHbyA sets
// HbyA = U_b, which drops the implicit part, so that a fixedFluxPressure
// patch takes its normal gradient from the explicit part alone: with fibres
// at rest it is K U/Dt too large, about the whole drag density of the cell,
// and the pressure extrapolated to the face misses the weight of the fibres
// in the half cell next to it (in the fluidised bed test 2-3 % of the bed
// weight). The boundary value here is the whole force density of the
// cell, explicit part + (diag/V) U_c (diag = -K V/Dt, U_c the gas in the
// cell at the start of the step): the momentum the fibres took from the gas
// in that cell per time, what the cell's own momentum balance carries. The
// fluxes and the solution inside are unchanged (the face flux is fixed by
// U_b); only the pressure on the face, what an inlet pressure probe reads,
// changes.
{
    const scalarField KbyDt(-cloudSU.diag()/mesh.V());
    volVectorField::Boundary& SUb = cloudVolSUSu.boundaryFieldRef();
    forAll(SUb, patchi)
    {
        const fvPatchVectorField& Ub = Uc.boundaryField()[patchi];
        if (Ub.coupled() || !Ub.fixesValue())
        {
            continue;
        }
        const labelUList& faceCells = mesh.boundary()[patchi].faceCells();
        forAll(faceCells, facei)
        {
            const label celli = faceCells[facei];
            SUb[patchi][facei] =
                cloudVolSUSu.primitiveField()[celli]
              - KbyDt[celli]*Uc.primitiveField()[celli];
        }
    }
}
