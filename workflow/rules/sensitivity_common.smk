# Helpers of the sensitivity rules (workflow/rules/sensitivity.smk, which includes this
# file; no rules here: the linter wants functions and rules apart). SENS holds every
# alternative of this profile (workflow/scripts/sensitivity.py), planned when the Snakefile is
# parsed, so that a bad alternative file stops a dry run naming the file and the key.

import sensitivity as SENSITIVITY  # noqa: E402  (workflow/scripts/sensitivity.py)
from trust_table import BadInput as _DeparturesError, load_departures as _load_departures  # noqa: E402

SENS_DIR = "config/profiles/sensitivity"
SENS_DEPARTURES = "config/departures.yaml"
SENS_OF = (config.get("sensitivity") or {}).get("profile", config["profile"])
SP = f"{P}/sensitivity"


def _sensitivity_plans():
    """Every alternative of this profile, checked (file, schema, engine keys) and planned."""
    try:
        specs = SENSITIVITY.discover(SENS_DIR, SENS_OF)
        if not specs:
            return {}, []
        deps = _load_departures(SENS_DEPARTURES)
        for s in specs:
            try:
                validate(SENSITIVITY.deep_merge(config, s["overlay"]),
                         os.path.join(workflow.basedir, "schemas", "config.schema.yaml"))
            except WorkflowError as e:
                raise SENSITIVITY.BadAlternative(f"{s['path']}: overlay: {e}") from None
        with open(os.path.join(workflow.basedir, "schemas", "engine_keys.json"), encoding="utf-8") as f:
            keys = json.load(f)
        return SENSITIVITY.plan_all(SENS_DIR, config, PLAN, deps, keys, of=SENS_OF), deps
    except (SENSITIVITY.BadAlternative, _DeparturesError) as e:
        raise WorkflowError(f"sensitivity: {e}")


SENS, SENS_DEPS = _sensitivity_plans()


def sens(wildcards):
    try:
        return SENS[wildcards.alt]
    except KeyError:
        raise WorkflowError(f"sensitivity: no alternative {wildcards.alt!r} of profile {SENS_OF} "
                            f"(in {SENS_DIR}: {', '.join(SENS) or 'none'})")


def sens_config(wildcards, name):
    """The engine config of one of an alternative's own specimens or runs."""
    try:
        return sens(wildcards).run_config(name)
    except KeyError as e:
        raise WorkflowError(str(e))


def sens_digest(wildcards, name):
    """As config_digest (common.smk): a param, so that a changed config reruns its job."""
    text = json.dumps(sens_config(wildcards, name), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def sens_state(wildcards):
    """The specimen a run shears: the profile's own where the alternative prepares it the same way."""
    a = sens(wildcards)
    if wildcards.run not in a.runs:
        raise WorkflowError(f"sensitivity {a.name}: no run {wildcards.run!r} (its runs: {', '.join(a.runs)})")
    return a.state_path(a.runs[wildcards.run]["state"])


def sens_manifest_inputs(wildcards):
    a = sens(wildcards)
    return {"kept": a.kept_summaries(), "ours": a.summaries()}


def sens_all_claims():
    if not SENS:
        raise WorkflowError(f"sensitivity: profile {SENS_OF} has no alternatives in {SENS_DIR} "
                            "(each names its profile under `profile:`; docs/sensitivity.md)")
    return [f"{SP}/{name}/{f}" for name in SENS for f in ("claims.json", "manifest.json")]
