"""Select rows of a sweep's results.csv or summary.csv by their option columns, not by configuration names.

Every row carries `option.NAME` columns with its configuration's effective options (docs/sweeps.md). A selection
names the options that matter; every option it does not name must be at its default, so that
`select(rows, D, init="msac", sampling="prosac", sprt=True, adaptive=True)` is MSAC with PROSAC and SPRT and
nothing else, whatever the configuration was called. D = option_defaults(noisevo_binary)."""
import json
import subprocess


def option_defaults(noisevo):
    """{name: default} from `noisevo options --json` (the library's InitOptions{} and RefineOptions{})."""
    table = json.loads(subprocess.run([noisevo, "options", "--json"], capture_output=True, text=True, check=True).stdout)
    return {o["name"]: o["default"] for o in table}


def same(text, value):
    """A CSV field against a Python value: bools as true/false, numbers numerically (None and inf: no limit)."""
    if isinstance(value, bool):
        return text == ("true" if value else "false")
    if value is None:
        value = float("inf")
    if isinstance(value, (int, float)):
        try:
            return float(text) == float(value)
        except ValueError:
            return False
    return text == str(value)


def select(rows, defaults, **want):
    unknown = set(want) - set(defaults)
    if unknown:
        raise ValueError("not options: %s (noisevo options lists them)" % sorted(unknown))
    if rows and "option.init" not in rows[0]:
        raise ValueError("these rows have no option columns (a sweep written before noisevo had them): rerun it")
    return [r for r in rows if all(same(r["option." + n], want.get(n, d)) for n, d in defaults.items())]


def one(rows, defaults, where=None, **want):
    """The single row with these options (and, in `where`, these other columns, e.g. an axis value)."""
    found = [r for r in select(rows, defaults, **want)
             if all(same(r[k], v) for k, v in (where or {}).items())]
    if len(found) != 1:
        raise ValueError("%d rows with %s %s (expected one)" % (len(found), want, where or ""))
    return found[0]
