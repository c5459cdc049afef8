#!/usr/bin/env python3
"""Offline validation of deploy/agones/*.yaml (run by tests/agones/validate.sh).

1. Schemas. Kubernetes kinds (the PersistentVolumeClaim, and the Fleet's embedded pod template
   as a core/v1 PodTemplate) against Kubernetes' own OpenAPI schemas, strict (unknown fields are
   errors), for each Kubernetes version Agones supports, with `kubernetes-validate` (PyPI).
   Agones kinds against the JSON schemas in tests/agones/schemas/: the CRDs' openAPIV3Schema
   (Fleet, FleetAutoscaler) and, for GameServerAllocation (an aggregated API, no CRD), one
   written from Agones' Go types — also strict.
2. The rules Agones' admission webhooks and the API server add (label keys, names, buffer
   policy, the game server container and its ports).
3. Agreement with the code: the health settings and the SDK timer (src/agones.rs), the port and
   data dir in the container's arguments, the labels the server sets and the allocation selects,
   the KAPPA_AGONES_* variables the server reads, the drain time and the grace period, the
   image's user.
4. Self-test: known-bad variants of the manifests must be rejected, so no check is vacuous.

Exit status 0 when everything holds; 1 with one line per problem otherwise.
"""

from __future__ import annotations

import copy
import glob
import json
import os
import re
import sys
from typing import Any, Callable

import jsonschema
import kubernetes_validate.utils as kv
import yaml

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DEPLOY = os.path.join(ROOT, "deploy", "agones")
SCHEMAS = os.path.join(ROOT, "tests", "agones", "schemas")
AGONES_RS = os.path.join(ROOT, "server", "kappa-server", "src", "agones.rs")
LIB_RS = os.path.join(ROOT, "server", "kappa-server", "src", "lib.rs")
DOCKERFILE = os.path.join(ROOT, "Dockerfile")
# Agones 1.5x–1.6x support three Kubernetes releases among these; kubernetes-validate bundles them.
K8S_VERSIONS = os.environ.get("K8S_VERSIONS", "1.33,1.34,1.35,1.36").split(",")
SDK_PREFIX = "agones.dev/sdk-"
AGONES_KINDS = {
    ("agones.dev/v1", "Fleet"): "fleet.agones.dev-v1.json",
    ("autoscaling.agones.dev/v1", "FleetAutoscaler"): "fleetautoscaler.autoscaling.agones.dev-v1.json",
    ("allocation.agones.dev/v1", "GameServerAllocation"): "gameserverallocation.allocation.agones.dev-v1.json",
}

DNS_LABEL = re.compile(r"^[a-z0-9]([-a-z0-9]*[a-z0-9])?$")
LABEL_NAME = re.compile(r"^[A-Za-z0-9]([-A-Za-z0-9_.]*[A-Za-z0-9])?$")


def valid_label_key(key: str) -> bool:
    prefix, _, name = key.rpartition("/")
    if "/" in prefix:
        return False
    if not name or len(name) > 63 or not LABEL_NAME.match(name):
        return False
    if prefix:
        if len(prefix) > 253:
            return False
        return all(len(p) <= 63 and DNS_LABEL.match(p) for p in prefix.split("."))
    return True


def valid_label_value(value: Any) -> bool:
    return isinstance(value, str) and (value == "" or (len(value) <= 63 and bool(LABEL_NAME.match(value))))


# --- facts from the code ------------------------------------------------------------------------


def rust_facts() -> dict[str, Any]:
    src = open(AGONES_RS, encoding="utf-8").read()

    def duration(name: str) -> float:
        m = re.search(rf"const {name}: Duration = Duration::from_(secs|millis)\((\d+)\)", src)
        if not m:
            raise SystemExit(f"validate: {AGONES_RS}: no `const {name}: Duration = …` (renamed?)")
        return int(m.group(2)) / (1000.0 if m.group(1) == "millis" else 1.0)

    m = re.search(r"const HEALTH_FAILURE_THRESHOLD: u32 = (\d+);", src)
    if not m:
        raise SystemExit(f"validate: {AGONES_RS}: no HEALTH_FAILURE_THRESHOLD")
    labels = dict(re.findall(r'const (LABEL_[A-Z]+): &str = "([^"]+)";', src))
    if not labels:
        raise SystemExit(f"validate: {AGONES_RS}: no LABEL_* constants")
    lib = open(LIB_RS, encoding="utf-8").read()
    d = re.search(r"const SESSION_DRAIN_TIMEOUT: [\w:]*Duration = [\w:]*Duration::from_secs\((\d+)\)", lib)
    if not d:
        raise SystemExit(f"validate: {LIB_RS}: no SESSION_DRAIN_TIMEOUT (renamed?)")
    return {
        "health_period": duration("HEALTH_PERIOD"),
        "ping_every": duration("HEALTH_PING_EVERY"),
        "failure_threshold": int(m.group(1)),
        "labels": labels,
        "env": set(re.findall(r'"(KAPPA_AGONES[A-Z_]*)"', src)),
        "drain_seconds": int(d.group(1)),
    }


# --- the checks ---------------------------------------------------------------------------------


class Problems(list):
    def add(self, where: str, what: str) -> None:
        self.append(f"{where}: {what}")


def schema_check(doc: dict, where: str, problems: Problems) -> None:
    key = (doc.get("apiVersion"), doc.get("kind"))
    if key in AGONES_KINDS:
        schema = json.load(open(os.path.join(SCHEMAS, AGONES_KINDS[key]), encoding="utf-8"))
        validator = jsonschema.Draft202012Validator(schema)
        for e in sorted(validator.iter_errors(doc), key=lambda e: list(e.path)):
            path = ".".join(str(p) for p in e.path) or "(top)"
            problems.add(where, f"{path}: {e.message}")
    elif isinstance(key[0], str) and ("agones.dev" in key[0]):
        problems.add(where, f"no schema for {key[0]} {key[1]}")
    else:
        k8s_check(doc, where, problems)


def k8s_check(doc: dict, where: str, problems: Problems) -> None:
    for version in K8S_VERSIONS:
        try:
            kv.validate(doc, version, strict=True)
        except kv.ValidationError as e:
            path = ".".join(str(p) for p in e.path) or "(top)"
            problems.add(where, f"Kubernetes {version}: {path}: {e.message}")
        except kv.SchemaNotFoundError:
            problems.add(where, f"Kubernetes {version} has no {doc.get('apiVersion')} {doc.get('kind')}")


def metadata_check(doc: dict, where: str, problems: Problems) -> None:
    meta = doc.get("metadata") or {}
    name = meta.get("name") or meta.get("generateName", "").rstrip("-")
    if not name or not DNS_LABEL.match(name):
        problems.add(where, f"metadata name {name!r} is no DNS label")
    labels_check(meta.get("labels"), f"{where} metadata.labels", problems)


def labels_check(labels: Any, where: str, problems: Problems) -> None:
    for k, v in (labels or {}).items():
        if not valid_label_key(k):
            problems.add(where, f"invalid label key {k!r}")
        if not valid_label_value(v):
            problems.add(where, f"invalid label value {k}={v!r}")


def fleet_checks(fleet: dict, where: str, facts: dict, problems: Problems) -> None:
    spec = fleet["spec"]["template"]["spec"]
    pod = spec["template"]
    labels_check(fleet["spec"]["template"].get("metadata", {}).get("labels"), f"{where} template labels", problems)
    labels_check(pod.get("metadata", {}).get("labels"), f"{where} pod labels", problems)
    # The pod template against Kubernetes' own PodTemplateSpec.
    k8s_check({"apiVersion": "v1", "kind": "PodTemplate", "metadata": {"name": "kappa"}, "template": pod},
              f"{where} spec.template.spec.template", problems)
    containers = {c.get("name"): c for c in pod["spec"]["containers"]}
    name = spec.get("container") or (next(iter(containers)) if len(containers) == 1 else None)
    if name not in containers:
        problems.add(where, f"spec.template.spec.container {name!r} names no container")
        return
    c = containers[name]
    ports = spec.get("ports") or []
    names = [p.get("name") for p in ports]
    if len(set(names)) != len(names):
        problems.add(where, "port names are not unique")
    http = [p for p in ports if p.get("name") == "http"]
    if len(http) != 1:
        problems.add(where, "want exactly one port named http (host-match.sh looks it up by name)")
    else:
        p = http[0]
        if p.get("protocol") != "TCP":
            problems.add(where, "the http port must be TCP (HTTP and WebSocket)")
        if p.get("portPolicy", "Dynamic") == "Static" and "hostPort" not in p:
            problems.add(where, "portPolicy Static needs a hostPort")
        args = c.get("args") or []
        bind = args[args.index("--bind") + 1] if "--bind" in args else None
        if bind != f"0.0.0.0:{p.get('containerPort')}":
            problems.add(where, f"--bind {bind!r} does not listen on every interface at containerPort {p.get('containerPort')}")
    health = spec.get("health") or {}
    if health.get("disabled"):
        problems.add(where, "health checking is disabled")
    if health.get("periodSeconds") != facts["health_period"]:
        problems.add(where, f"health.periodSeconds {health.get('periodSeconds')} != HEALTH_PERIOD {facts['health_period']} s of src/agones.rs")
    if health.get("failureThreshold") != facts["failure_threshold"]:
        problems.add(where, f"health.failureThreshold {health.get('failureThreshold')} != HEALTH_FAILURE_THRESHOLD {facts['failure_threshold']}")
    if not facts["ping_every"] < health.get("periodSeconds", 5):
        problems.add(where, f"the SDK pings every {facts['ping_every']} s, not within one period")
    if health.get("initialDelaySeconds", 5) < 1:
        problems.add(where, "health.initialDelaySeconds leaves no time to connect to the sidecar")
    grace = pod["spec"].get("terminationGracePeriodSeconds", 30)
    if grace < facts["drain_seconds"] + 10:
        problems.add(where, f"terminationGracePeriodSeconds {grace} leaves no margin over the {facts['drain_seconds']} s session drain")
    # Replays: --data-dir on a mounted volume.
    args = c.get("args") or []
    data_dir = args[args.index("--data-dir") + 1] if "--data-dir" in args else None
    mounts = {m["mountPath"]: m["name"] for m in c.get("volumeMounts") or []}
    volumes = {v["name"]: v for v in pod["spec"].get("volumes") or []}
    if data_dir not in mounts or mounts[data_dir] not in volumes:
        problems.add(where, f"--data-dir {data_dir!r} is not a mounted volume (replays would die with the container)")
    res = c.get("resources") or {}
    for kind in ("requests", "limits"):
        for r in ("cpu", "memory"):
            if r not in (res.get(kind) or {}):
                problems.add(where, f"container resources.{kind}.{r} missing")
    for e in c.get("env") or []:
        if e["name"].startswith("KAPPA_AGONES") and e["name"] not in facts["env"]:
            problems.add(where, f"env {e['name']} is not read by src/agones.rs")
    sec = pod["spec"].get("securityContext") or {}
    user = sec.get("runAsUser")
    if os.path.exists(DOCKERFILE) and user is not None:
        if not re.search(rf"useradd[^\n]*--uid {user}\b", open(DOCKERFILE, encoding="utf-8").read()):
            problems.add(where, f"runAsUser {user} is not the image's user (Dockerfile useradd --uid)")


def autoscaler_checks(fas: dict, where: str, fleets: dict, problems: Problems) -> None:
    spec = fas["spec"]
    if spec["fleetName"] not in fleets:
        problems.add(where, f"fleetName {spec['fleetName']!r} is no Fleet here")
    policy = spec["policy"]
    if policy["type"] == "Buffer":
        b = policy.get("buffer")
        if not b:
            problems.add(where, "policy Buffer without buffer")
            return
        size = b.get("bufferSize", 5)
        lo, hi = b.get("minReplicas", 0), b["maxReplicas"]
        if isinstance(size, str):
            if not re.fullmatch(r"[1-9][0-9]?%|100%", size):
                problems.add(where, f"bufferSize {size!r}: a percentage must be 1%..100%")
            elif lo < 1:
                problems.add(where, "a percentage bufferSize needs minReplicas ≥ 1")
        else:
            if size < 1:
                problems.add(where, "bufferSize must be ≥ 1")
            if lo and lo < size:
                problems.add(where, f"minReplicas {lo} < bufferSize {size}")
            if hi < size:
                problems.add(where, f"maxReplicas {hi} < bufferSize {size}")
        if hi < lo:
            problems.add(where, f"maxReplicas {hi} < minReplicas {lo}")


def allocation_checks(gsa: dict, where: str, fleets: dict, facts: dict, problems: Problems) -> None:
    spec = gsa["spec"]
    if spec.get("selectors") and (spec.get("required") or spec.get("preferred")):
        problems.add(where, "selectors cannot be combined with the deprecated required/preferred")
    sdk_labels = {SDK_PREFIX + v for v in facts["labels"].values()}
    for i, s in enumerate(spec.get("selectors") or []):
        w = f"{where} spec.selectors[{i}]"
        labels_check(s.get("matchLabels"), w, problems)
        for e in s.get("matchExpressions") or []:
            if not valid_label_key(e["key"]):
                problems.add(w, f"invalid label key {e['key']!r}")
            if e["operator"] in ("In", "NotIn") and not e.get("values"):
                problems.add(w, f"operator {e['operator']} needs values")
        fleet = (s.get("matchLabels") or {}).get("agones.dev/fleet")
        if fleet not in fleets:
            problems.add(w, f"selects agones.dev/fleet={fleet!r}, which is no Fleet here")
        for k in s.get("matchLabels") or {}:
            if k.startswith(SDK_PREFIX) and k not in sdk_labels:
                problems.add(w, f"selects {k}, which the server never sets (it sets {sorted(sdk_labels)})")
    labels_check((spec.get("metadata") or {}).get("labels"), f"{where} spec.metadata", problems)


def validate(docs: list[tuple[str, dict]], facts: dict) -> Problems:
    problems = Problems()
    fleets = {d["metadata"]["name"]: d for _, d in docs if d.get("kind") == "Fleet" and "name" in d.get("metadata", {})}
    pvcs = {d["metadata"]["name"] for _, d in docs if d.get("kind") == "PersistentVolumeClaim"}
    for where, doc in docs:
        before = len(problems)
        schema_check(doc, where, problems)
        metadata_check(doc, where, problems)
        if len(problems) > before:
            continue  # the semantic checks assume the schema holds
        kind = doc["kind"]
        if kind == "Fleet":
            fleet_checks(doc, where, facts, problems)
            for v in doc["spec"]["template"]["spec"]["template"]["spec"].get("volumes") or []:
                claim = (v.get("persistentVolumeClaim") or {}).get("claimName")
                if claim and claim not in pvcs:
                    problems.add(where, f"volume {v['name']} claims {claim!r}, which is no PersistentVolumeClaim here")
        elif kind == "FleetAutoscaler":
            autoscaler_checks(doc, where, fleets, problems)
        elif kind == "GameServerAllocation":
            allocation_checks(doc, where, fleets, facts, problems)
    kinds = {d.get("kind") for _, d in docs}
    for want in ("Fleet", "FleetAutoscaler", "GameServerAllocation"):
        if want not in kinds:
            problems.add(DEPLOY, f"no {want}")
    return problems


def load() -> list[tuple[str, dict]]:
    docs = []
    for path in sorted(glob.glob(os.path.join(DEPLOY, "*.yaml"))):
        rel = os.path.relpath(path, ROOT)
        with open(path, encoding="utf-8") as f:
            for i, d in enumerate(yaml.safe_load_all(f)):
                if d:
                    docs.append((f"{rel}#{i}", d))
    return docs


# --- self-test: each mutation must be caught -----------------------------------------------------


def mutate(docs, kind: str, change: Callable[[dict], None]):
    out = copy.deepcopy(docs)
    for _, d in out:
        if d.get("kind") == kind:
            change(d)
    return out


def pod(d: dict) -> dict:
    return d["spec"]["template"]["spec"]["template"]["spec"]


BAD = [
    ("an unknown Fleet field", "Fleet", lambda d: d["spec"].__setitem__("replica", 2)),
    ("a misspelt health field", "Fleet", lambda d: d["spec"]["template"]["spec"]["health"].__setitem__("period", 5)),
    ("a health period the SDK timer does not match", "Fleet", lambda d: d["spec"]["template"]["spec"]["health"].__setitem__("periodSeconds", 1)),
    ("an unknown pod field", "Fleet", lambda d: pod(d).__setitem__("restartPolicyy", "Never")),
    ("a bad container resource", "Fleet", lambda d: pod(d)["containers"][0]["resources"].__setitem__("request", {})),
    ("a UDP game port", "Fleet", lambda d: d["spec"]["template"]["spec"]["ports"][0].__setitem__("protocol", "UDP")),
    ("a bind on another port", "Fleet", lambda d: d["spec"]["template"]["spec"]["ports"][0].__setitem__("containerPort", 7777)),
    ("a misspelt KAPPA_AGONES variable", "Fleet", lambda d: pod(d)["containers"][0]["env"].append({"name": "KAPPA_AGONES_ALLOCATION", "value": "full"})),
    ("a replay dir on no volume", "Fleet", lambda d: pod(d)["containers"][0].__setitem__("volumeMounts", [])),
    ("a too short grace period", "Fleet", lambda d: pod(d).__setitem__("terminationGracePeriodSeconds", 5)),
    ("an unknown policy type", "FleetAutoscaler", lambda d: d["spec"]["policy"].__setitem__("type", "Buffered")),
    ("minReplicas below bufferSize", "FleetAutoscaler", lambda d: d["spec"]["policy"]["buffer"].__setitem__("minReplicas", 1)),
    ("an autoscaler of another fleet", "FleetAutoscaler", lambda d: d["spec"].__setitem__("fleetName", "other")),
    ("a label key with two slashes (SetLabel('kappa.arcade/matches'))", "GameServerAllocation",
     lambda d: d["spec"]["selectors"][0]["matchLabels"].__setitem__("agones.dev/sdk-kappa.arcade/matches", "1")),
    ("a label the server never sets", "GameServerAllocation",
     lambda d: d["spec"]["selectors"][0]["matchLabels"].__setitem__("agones.dev/sdk-kappa-free", "true")),
    ("a bad gameServerState", "GameServerAllocation", lambda d: d["spec"]["selectors"][0].__setitem__("gameServerState", "Shutdown")),
    ("selectors with required", "GameServerAllocation", lambda d: d["spec"].__setitem__("required", {"matchLabels": {"agones.dev/fleet": "kappa"}})),
    ("an unknown PVC field", "PersistentVolumeClaim", lambda d: d["spec"].__setitem__("accessMode", ["ReadWriteMany"])),
]


def main() -> int:
    facts = rust_facts()
    docs = load()
    problems = validate(docs, facts)
    for p in problems:
        print(f"ERROR {p}")
    for what, kind, change in BAD:
        if not validate(mutate(docs, kind, change), facts):
            problems.add("self-test", f"{what} was not rejected")
            print(f"ERROR self-test: {what} was not rejected")
    if problems:
        print(f"validate: {len(problems)} problem(s)")
        return 1
    kinds = ", ".join(f"{d['kind']} {d['metadata'].get('name') or d['metadata'].get('generateName')}" for _, d in docs)
    if os.path.exists(DOCKERFILE) and "--features agones" not in open(DOCKERFILE, encoding="utf-8").read():
        print("NOTE the Dockerfile builds kappa-server without --features agones: the Fleet needs an image "
              "built with it (deploy/agones/README.md, step 2)")
    print(f"validate: {len(docs)} manifests valid ({kinds}) against Kubernetes {', '.join(K8S_VERSIONS)} "
          f"and the Agones schemas; {len(BAD)} known-bad variants rejected")
    return 0


if __name__ == "__main__":
    sys.exit(main())
