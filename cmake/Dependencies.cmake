# All dependencies come from Debian 12 packages (see scripts/install-deps.sh).
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus 3.3 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(Threads REQUIRED)
# CGAL 5.5 is header-only; its CMake config warns unless the build type is Release.
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL 5.5 REQUIRED)
find_package(GDAL 3.6 CONFIG REQUIRED)   # GDAL::GDAL (DEM cross-sections)
find_package(PROJ 9 CONFIG REQUIRED)     # PROJ::proj (geodesic distances)
# gmsh 4.8: libgmsh-dev ships no CMake config.
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(GMSH_LIBRARY gmsh REQUIRED)
add_library(hpmseis_gmsh INTERFACE)
target_include_directories(hpmseis_gmsh SYSTEM INTERFACE ${GMSH_INCLUDE_DIR})
target_link_libraries(hpmseis_gmsh INTERFACE ${GMSH_LIBRARY})

if(HPMSEIS_WITH_VTK)
  # VTK 9.1 (Debian 12): its VTK::mpi link interface names MPI::MPI_C, so MPI (C) must be found first.
  find_package(MPI COMPONENTS C)
  find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonColor IOXML IOImage
               ChartsCore ViewsContext2D RenderingCore RenderingContextOpenGL2 RenderingOpenGL2
               RenderingFreeType InteractionStyle)
  find_package(X11 REQUIRED)  # the plots check that a display opens before VTK renders
endif()

if(HPMSEIS_BUILD_TESTS)
  find_package(GTest REQUIRED)
  # Debian's interpreter, which has python3-meshio and python3-numpy (not a pyenv one).
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
endif()
