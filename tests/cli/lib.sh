# What the command's end-to-end tests share (sourced by test_cli.sh, test_bad_inputs.sh,
# test_batch.sh and test_mpi.sh): counted checks, each printing what it looked at, and a
# poll.
checks=0
failures=0

# expect CODE NEEDLE -- command...: the exit status is CODE and stdout+stderr contain NEEDLE
expect() {
    want=$1
    needle=$2
    shift 3
    checks=$((checks + 1))
    out=$("$@" 2>&1)
    code=$?
    if [ "$code" -eq "$want" ] && printf '%s' "$out" | grep -qF -- "$needle"; then
        echo "ok   exit $code, '$needle': $*"
    else
        echo "FAIL exit $code (want $want), want '$needle' in output of: $*"
        printf '%s\n' "$out" | head -5 | sed 's/^/     /'
        failures=$((failures + 1))
    fi
}

# check DESCRIPTION -- test...
check() {
    what=$1
    shift 2
    checks=$((checks + 1))
    if "$@"; then
        echo "ok   $what"
    else
        echo "FAIL $what"
        failures=$((failures + 1))
    fi
}

# wait_for SECONDS TEST...: poll TEST every 20 ms until it holds (0) or time runs out (1)
wait_for() {
    tries=$(($1 * 50))
    shift
    while [ "$tries" -gt 0 ]; do
        "$@" && return 0
        sleep 0.02
        tries=$((tries - 1))
    done
    return 1
}
