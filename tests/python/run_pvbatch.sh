#!/bin/sh
# Runs a paraview.simple script with pvbatch:  run_pvbatch.sh SCRIPT [ARGS...]
# Exits 77 (the tests' SKIP_RETURN_CODE) only when ParaView is not installed (no pvbatch);
# once it is, every problem (missing Python modules, no X server, a failed check) is a failure.
# Debian's python3-paraview conflicts with libvtk9-dev, so scripts/install-deps.sh unpacks it
# to $HPMSEIS_PV_DIR (default /opt/hpmseis-pv) and this puts it on PYTHONPATH.
set -u
pv_dir=${HPMSEIS_PV_DIR:-/opt/hpmseis-pv}
pvbatch=${PVBATCH:-$(command -v pvbatch || true)}
if [ -z "$pvbatch" ]; then
  echo "run_pvbatch: SKIP: ParaView is not installed (no pvbatch on PATH; scripts/install-deps.sh installs it)"
  exit 77
fi
# Its physical directory: run as /bin/pvbatch (merged /usr) it puts //lib/python3/dist-packages,
# python3-vtk9's VTK 9.1, ahead of PYTHONPATH and crashes on import.
pvbatch=$(cd "$(dirname "$pvbatch")" && pwd -P)/$(basename "$pvbatch")
site=$pv_dir/usr/lib/python3/dist-packages
if [ -f "$site/paraview/simple.py" ]; then
  # First on the path: its vtkmodules (ParaView's VTK) must shadow python3-vtk9's (VTK 9.1).
  PYTHONPATH=$site${PYTHONPATH:+:$PYTHONPATH}
  export PYTHONPATH
  want=$(dpkg-query -W -f='${Version}' paraview 2>/dev/null || true)
  have=$(cat "$pv_dir/.version" 2>/dev/null || true)
  if [ -n "$want" ] && [ "$want" != "$have" ]; then
    echo "run_pvbatch: FAIL: $pv_dir holds python3-paraview '$have' but paraview $want is installed;" \
         "run scripts/install-deps.sh as root"
    exit 1
  fi
elif dpkg-query -W -f='${Status}' paraview 2>/dev/null | grep -q "install ok installed" &&
     ! dpkg-query -W -f='${Status}' python3-paraview 2>/dev/null | grep -q "install ok installed"; then
  echo "run_pvbatch: FAIL: paraview is installed without its Python modules ($site/paraview" \
       "is missing); run scripts/install-deps.sh as root"
  exit 1
fi
# --dr: ignore the user's ParaView settings; --no-mpi: saves 0.5 s of MPI start-up.
if [ -n "${DISPLAY:-}" ]; then
  "$pvbatch" --dr --no-mpi "$@"
  status=$?
elif command -v xvfb-run >/dev/null 2>&1; then
  # -n before -a (xvfb-run applies them in order): search for a free display from a number
  # derived from the PID, so parallel ctest jobs do not race for the same one. -e keeps Xvfb's
  # messages for a failure. 24-bit screen larger than any screenshot. -noreset: pvbatch probes
  # the display, disconnects, then reconnects; by default Xvfb resets when its last client
  # leaves, and under load the reconnect hits the reset (ECONNRESET, "bad X server connection").
  xlog=$(mktemp)
  xvfb-run -n $((100 + $$ % 400)) -a -e "$xlog" -s "-screen 0 1280x1024x24 -noreset" \
    "$pvbatch" --dr --no-mpi "$@"
  status=$?
  [ "$status" -ne 0 ] && [ -s "$xlog" ] && { echo "run_pvbatch: xvfb-run/Xvfb said:"; cat "$xlog"; }
  rm -f "$xlog"
else
  echo "run_pvbatch: FAIL: ParaView is installed but there is no X display (DISPLAY is unset)" \
       "and no xvfb-run; install xvfb and xauth (scripts/install-deps.sh)"
  exit 1
fi
# A script's own 77 must not read as a skip.
[ "$status" -eq 77 ] && status=1
[ "$status" -ne 0 ] && echo "run_pvbatch: FAIL: pvbatch $* exited with status $status"
exit "$status"
