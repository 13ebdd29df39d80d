"""Pass/fail bookkeeping shared by the python read-back tests.

check(cond, what) records one check (and prints FAIL lines; with show_passes = True, 'ok:' lines
too, for drivers whose log is read as a record of what was verified); run_checks(main) calls main, records an
exception as a failure, prints 'N passed, N failed' and exits 1 on a failure or when no check ran
(ctest judges the drivers by their exit code). skip(why) prints 'SKIPPED: why' and exits 77
(ctest's SKIP_RETURN_CODE).
"""
import sys

failures = []
passed = 0
show_passes = False


def check(cond, what):
    global passed
    if cond:
        passed += 1
        if show_passes:
            print("ok:  ", what)
    else:
        failures.append(what)
        print("FAIL:", what)


def run_checks(main):
    try:
        main()
    except Exception as e:  # an unreadable file is a failure, reported as such
        failures.append("exception: %r" % (e,))
        print("FAIL: exception", repr(e))
    print("%d passed, %d failed" % (passed, len(failures)))
    if passed == 0 and not failures:
        print("FAIL: no check ran")
    sys.exit(1 if failures or passed == 0 else 0)


def skip(why):
    print("SKIPPED:", why)
    sys.exit(77)
