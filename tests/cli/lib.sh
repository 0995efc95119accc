# What the command's end-to-end tests share (sourced by test_cli.sh, test_bad_inputs.sh,
# test_batch.sh and test_mpi.sh): the scripts' arguments, counted checks, each printing
# what it looked at, the closing count, and a poll.
checks=0
failures=0

# take_arguments NAME GEOBOUND EXAMPLE_DATA_DIR TMP_DIR: the arguments of test_cli.sh,
# test_bad_inputs.sh and test_batch.sh as $geobound, $data and $mesh (the shipped scan
# in it); $tmp, TMP_DIR/NAME, made anew and empty
take_arguments() {
    geobound=$2
    data=$3
    mesh=$data/demosthenes_photoscan_lowres.ply
    tmp=$4/$1
    rm -rf "$tmp"
    mkdir -p "$tmp"
}

# passed LINE / failed LINE: a check's verdict, printed and counted
passed() {
    checks=$((checks + 1))
    echo "ok   $1"
}
failed() {
    checks=$((checks + 1))
    failures=$((failures + 1))
    echo "FAIL $1"
}

# summary NAME: the counts, and the script's status (0 when no check failed)
summary() {
    echo "$1: $checks checks, $failures failed"
    [ "$failures" -eq 0 ]
}

# expect CODE NEEDLE -- command...: the exit status is CODE and stdout+stderr contain NEEDLE
expect() {
    want=$1
    needle=$2
    shift 3
    out=$("$@" 2>&1)
    code=$?
    if [ "$code" -eq "$want" ] && printf '%s' "$out" | grep -qF -- "$needle"; then
        passed "exit $code, '$needle': $*"
    else
        failed "exit $code (want $want), want '$needle' in output of: $*"
        printf '%s\n' "$out" | head -5 | sed 's/^/     /'
    fi
}

# check DESCRIPTION -- test...
check() {
    what=$1
    shift 2
    if "$@"; then
        passed "$what"
    else
        failed "$what"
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
