# Sourced by the bench scripts that time whole commands: measure LABEL COMMAND... runs COMMAND with
# its stdout and stderr in $WORK/LABEL.out and .err and prints "LABEL wall_s cpu_s peak_MB" (GNU
# time: user + system seconds, the largest resident set). Needs $WORK.
measure() {
  local label=$1
  shift
  /usr/bin/time -f "%e %U %S %M" -o "$WORK/time" "$@" > "$WORK/$label.out" 2> "$WORK/$label.err"
  read -r wall user sys peak < "$WORK/time"
  printf '%s %s %.1f %.0f\n' "$label" "$wall" "$(echo "$user + $sys" | bc)" "$(echo "$peak / 1024" | bc)"
}
