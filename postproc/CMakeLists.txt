# Stage 4: outputs and analysis: seismogram files, summary JSON, ParaView series (VTK),
# waveform misfits, and the exact solutions used for verification.
add_library(hpmseis_postproc
  seismogram_csv.cpp
  json.cpp
  misfit.cpp
  green2d.cpp
  lamb2d.cpp
  initial_wave.cpp
  time_dispersion.cpp)
target_link_libraries(hpmseis_postproc PUBLIC hpmseis_core PRIVATE hpmseis_warnings)
if(HPMSEIS_WITH_VTK)
  target_sources(hpmseis_postproc PRIVATE vtk_output.cpp plots.cpp virtual_display.cpp)
  # Plots: VTK's 2D charts rendered with OpenGL on an X display (a private Xvfb when headless).
  set(HPMSEIS_VTK_PLOT_MODULES VTK::ChartsCore VTK::ViewsContext2D VTK::RenderingContextOpenGL2
      VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::RenderingCore VTK::IOImage VTK::IOXML
      VTK::CommonColor VTK::CommonDataModel VTK::CommonCore VTK::InteractionStyle)
  target_link_libraries(hpmseis_postproc PRIVATE ${HPMSEIS_VTK_PLOT_MODULES} X11::X11)
  # Registers the OpenGL implementations of the rendering classes (object factories).
  vtk_module_autoinit(TARGETS hpmseis_postproc MODULES ${HPMSEIS_VTK_PLOT_MODULES})
  target_compile_definitions(hpmseis_postproc PUBLIC HPMSEIS_WITH_VTK=1)
endif()
# Seismic Unix (.su) and SAC binary seismograms (docs/formats.md).
target_sources(hpmseis_postproc PRIVATE seismogram_su.cpp seismogram_sac.cpp)
