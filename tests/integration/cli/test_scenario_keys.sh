#!/usr/bin/env bash
# Every scenario key is documented: derives the dotted key paths from the indented YAML that
# `ibvs resolve` prints (every key with its default) and checks that each appears in backticks
# in a table row of scenarios/README.md (`camera.distortion.k1`; a brace form such as
# `camera.distortion.{k1,k2}` does not count). Prints the missing keys and fails.
# Usage: test_scenario_keys.sh IBVS_BINARY README
set -uo pipefail
IBVS="$1"
README="$2"
[[ -f "$README" ]] || { echo "FAIL: $README: no such file"; exit 1; }

if ! resolved=$("$IBVS" resolve 2>&1); then
  echo "FAIL: '$IBVS resolve' exited non-zero:"
  echo "$resolved"
  exit 1
fi

# Block-style YAML as ScenarioToYaml writes it: a line `name:` opens a section, `name: value` is
# a key; the indentation gives the nesting. Comments and blank lines are skipped.
keys=$(awk '
  /^[[:space:]]*(#|$)/ { next }
  {
    match($0, /^ */); indent = RLENGTH; line = substr($0, indent + 1)
    colon = index(line, ":")
    if (colon == 0) { printf "unparsable line %d: %s\n", NR, $0 > "/dev/stderr"; bad = 1; next }
    while (depth > 0 && ind[depth] >= indent) depth--
    depth++; ind[depth] = indent; name[depth] = substr(line, 1, colon - 1)
    if (substr(line, colon + 1) ~ /^[[:space:]]*$/) next   # a section
    path = name[1]; for (i = 2; i <= depth; i++) path = path "." name[i]
    print path
  }
  END { exit bad }' <<<"$resolved") || { echo "FAIL: cannot parse the output of ibvs resolve"; exit 1; }

# The parser must have found the whole table, nested keys included (else the check is vacuous).
count=$(grep -c . <<<"$keys")
for k in duration_s camera.width camera.distortion.k1 controller.nmpc.Np wind.dryden.enabled \
         metrics.convergence_tolerance; do
  grep -qxF "$k" <<<"$keys" || { echo "FAIL: '$k' not among the $count keys derived from ibvs resolve"; exit 1; }
done
if ((count < 100)); then echo "FAIL: only $count keys derived from ibvs resolve"; exit 1; fi

table=$(grep '^|' "$README")
missing=()
while read -r k; do
  grep -qF "\`$k\`" <<<"$table" || missing+=("$k")
done <<<"$keys"

if ((${#missing[@]})); then
  echo "FAIL: ${#missing[@]} of the $count keys that 'ibvs resolve' prints are not documented in"
  echo "      a table row of $README (write each key out in backticks, e.g. \`camera.width\`):"
  printf '  %s\n' "${missing[@]}"
  exit 1
fi
echo "ok: all $count scenario keys are documented in $README"
