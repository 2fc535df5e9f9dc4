"""Where an option has an effect, read from its typed applicability in `noisevo options --json` (the table's
Applicability: the initialisers and strategies it changes, the settings it needs). The tests set these keywords so
that an option they exercise is read, not refused as having no effect."""

SEQUENCE_STRATEGIES = ("window", "window_noise")  # refine a sliding window: `vo` and sweeps of sequences only


def where_it_applies(option):
    """{keyword: value}: the option's first initialiser and first pair strategy (a window's when it has no other),
    and the values it needs (confidence: adaptive=True)."""
    a = option["applies"]
    kw = {}
    if a["init"]:
        kw["init"] = a["init"][0]
    if a["refine"]:
        pair = [r for r in a["refine"] if r not in SEQUENCE_STRATEGIES]
        kw["refine"] = (pair or a["refine"])[0]
    for name, value in a["needs"].items():
        kw[name] = {"true": True, "false": False}.get(value, value)
    return kw


def needs_a_sequence(option):
    """True when the option applies only to a sliding window (it is read by `vo`, not by `estimate`)."""
    return bool(option["applies"]["refine"]) and all(r in SEQUENCE_STRATEGIES for r in option["applies"]["refine"])


def as_flags(kw):
    """The keywords as command-line flags: --name=value, bools as true/false."""
    return ["--%s=%s" % (k.replace("_", "-"), ("true" if v else "false") if isinstance(v, bool) else v)
            for k, v in kw.items()]
