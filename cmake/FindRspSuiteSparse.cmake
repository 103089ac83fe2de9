# Finds CHOLMOD and UMFPACK from Debian's libsuitesparse-dev (which ships no CMake config).
# Defines the imported target RspSuiteSparse::SuiteSparse and RspSuiteSparse_FOUND.
# When OpenBLAS is installed (Debian libopenblas0-pthread + libopenblas-pthread-dev), it is linked
# directly into every executable: its BLAS/LAPACK symbols then take precedence over the reference
# BLAS that CHOLMOD was linked against (whatever the system's libblas.so.3 alternative says), which
# makes CHOLMOD's supernodal factorization several times faster. RSP_USE_OPENBLAS=OFF disables it.
option(RSP_USE_OPENBLAS "Link OpenBLAS for CHOLMOD's supernodal kernels when it is installed" ON)
find_path(RSP_SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(RSP_CHOLMOD_LIBRARY cholmod)
find_library(RSP_UMFPACK_LIBRARY umfpack)
find_library(RSP_AMD_LIBRARY amd)
find_library(RSP_COLAMD_LIBRARY colamd)
find_library(RSP_SUITESPARSECONFIG_LIBRARY suitesparseconfig)

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(RspSuiteSparse DEFAULT_MSG
  RSP_SUITESPARSE_INCLUDE_DIR RSP_CHOLMOD_LIBRARY RSP_UMFPACK_LIBRARY
  RSP_AMD_LIBRARY RSP_COLAMD_LIBRARY RSP_SUITESPARSECONFIG_LIBRARY)

if(RspSuiteSparse_FOUND AND NOT TARGET RspSuiteSparse::SuiteSparse)
  set(_rsp_ss_libs "${RSP_CHOLMOD_LIBRARY};${RSP_UMFPACK_LIBRARY};${RSP_AMD_LIBRARY};${RSP_COLAMD_LIBRARY};${RSP_SUITESPARSECONFIG_LIBRARY}")
  set(_rsp_ss_defs "RSP_HAVE_SUITESPARSE=1")
  if(RSP_USE_OPENBLAS)
    find_library(RSP_OPENBLAS_LIBRARY NAMES openblas
      PATHS /usr/lib/x86_64-linux-gnu/openblas-pthread /usr/lib/openblas-pthread)
    mark_as_advanced(RSP_OPENBLAS_LIBRARY)
    if(RSP_OPENBLAS_LIBRARY)
      message(STATUS "rsp: OpenBLAS for CHOLMOD: ${RSP_OPENBLAS_LIBRARY}")
      list(PREPEND _rsp_ss_libs "${RSP_OPENBLAS_LIBRARY}")
      list(APPEND _rsp_ss_defs "RSP_HAVE_OPENBLAS=1")
    else()
      message(STATUS "rsp: OpenBLAS not found; CHOLMOD uses the system BLAS (slow supernodal factorization)")
    endif()
  endif()
  add_library(RspSuiteSparse::SuiteSparse INTERFACE IMPORTED)
  set_target_properties(RspSuiteSparse::SuiteSparse PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${RSP_SUITESPARSE_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${_rsp_ss_libs}"
    INTERFACE_COMPILE_DEFINITIONS "${_rsp_ss_defs}")
endif()
mark_as_advanced(RSP_SUITESPARSE_INCLUDE_DIR RSP_CHOLMOD_LIBRARY RSP_UMFPACK_LIBRARY
  RSP_AMD_LIBRARY RSP_COLAMD_LIBRARY RSP_SUITESPARSECONFIG_LIBRARY)
