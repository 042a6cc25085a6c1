"""Every scene key documented in docs/scene.md is listed by `hpmseis keys`, and every listed
key is documented: the two cannot drift apart.

usage: keys_match_docs.py HPMSEIS DOCS/scene.md
"""
import re
import subprocess
import sys


def documented(path):
    """{table.key} from the key tables of docs/scene.md (section "Tables and keys")."""
    keys, table, inside, key_table = set(), None, False, False
    for line in open(path, encoding="utf-8"):
        if line.startswith("## "):
            inside = line.startswith("## Tables and keys")
            continue
        if not inside:
            continue
        if line.startswith("### "):
            m = re.search(r"`\[\[?([a-z_]+)\]\]?`", line)
            table = m.group(1) if m else ("" if "top level" in line else None)
            continue
        # Only the rows of key tables (header "| key | ..."), not other tables of a section.
        if line.startswith("|") and not line.startswith("| `") and not line.startswith("| ---"):
            key_table = line.split("|")[1].strip() == "key"
            continue
        if table is None or not key_table or not line.startswith("| `"):
            continue
        first_cell = line.split("|")[1]
        for key in re.findall(r"`([A-Za-z0-9_]+)`", first_cell):
            keys.add(table + "." + key if table else key)
    return keys


def listed(exe):
    """{table.key} from `hpmseis keys` (array tables written source.N.f0)."""
    out = subprocess.run([exe, "keys"], check=True, capture_output=True, text=True).stdout
    keys = set()
    for line in out.splitlines():
        if not line or line[0] in "#[(":
            continue
        keys.add(line.split()[0].replace(".N.", "."))
    return keys


def main():
    exe, docs = sys.argv[1], sys.argv[2]
    d, k = documented(docs), listed(exe)
    if len(d) < 50 or len(k) < 50:
        sys.exit("too few keys found (docs %d, listing %d): the parsing of one of them broke"
                 % (len(d), len(k)))
    ok = True
    for key in sorted(d - k):
        print("documented in %s but not listed by hpmseis keys: %s" % (docs, key))
        ok = False
    for key in sorted(k - d):
        print("listed by hpmseis keys but not documented in %s: %s" % (docs, key))
        ok = False
    print("%d keys in both" % len(d & k))
    sys.exit(0 if ok else 1)


main()
