/*---------------------------------------------------------------------------*\
  chainFoam: a working libmetisDecomp for Debian's OpenFOAM v1912

Description
    Debian ships libmetisDecomp.so as a stub ("Attempted to use <metis>
    without the metisDecomp library loaded"). This translation unit compiles
    OpenFOAM's own metisDecomp.C from the cached v1912 source package
    (etc/setup) against Debian's libmetis; nothing of it is copied here.
    The library lands in FOAM_USER_LIBBIN, which etc/bashrc puts first on
    LD_LIBRARY_PATH, so the stock decomposePar loads it instead of the stub.
\*---------------------------------------------------------------------------*/

#include "metisDecomp.C"

// ************************************************************************* //
