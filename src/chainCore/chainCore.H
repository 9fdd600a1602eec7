/*---------------------------------------------------------------------------*\
  chainCore: umbrella header of the chain mechanics core
\*---------------------------------------------------------------------------*/
#ifndef chainCore_H
#define chainCore_H

#include "Types.H"
#include "Segment.H"
#include "Chain.H"
#include "Geometry.H"
#include "Wall.H"
#include "BroadPhase.H"
#include "ContactModel.H"
#include "ChainSystem.H"

#endif
