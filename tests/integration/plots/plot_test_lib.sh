# Shared by the plot tests (sourced): pass/fail counters, the Python check and a PNG check.
# Expects WORK to be set.
PY=/usr/bin/python3
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
pass() { echo "ok: $*"; }

# The set-up installs Debian's python3-matplotlib, python3-numpy and python3-yaml: their absence
# is a failure.
require_matplotlib() {
  if ! "$PY" -c "import matplotlib, numpy, yaml" 2>"$WORK/import.err"; then
    echo "FAIL: $PY cannot import matplotlib/numpy/yaml (apt-get install python3-matplotlib" \
         "python3-numpy python3-yaml; scripts/bootstrap installs them):"
    cat "$WORK/import.err"
    exit 1
  fi
}

is_png() {  # is_png FILE: PNG signature and more than 5 kB
  [[ -f "$1" ]] && [[ $(head -c 8 "$1" | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] &&
    [[ $(stat -c %s "$1") -gt 5000 ]]
}
