#!/usr/bin/env python3
"""Fails on an undocumented public enumerator in Doxygen's XML output (Doxygen 1.9 warns about an
undocumented enum but not about its enumerators).

    scripts/doc_enumerators.py XML_DIR
"""
import pathlib
import sys
import xml.etree.ElementTree as ET


def described(node):
    """Whether a brief or detailed description has any text."""
    for tag in ("briefdescription", "detaileddescription"):
        d = node.find(tag)
        if d is not None and "".join(d.itertext()).strip():
            return True
    return False


def main():
    if len(sys.argv) != 2:
        print("usage: doc_enumerators.py XML_DIR", file=sys.stderr)
        return 2
    xml_dir = pathlib.Path(sys.argv[1])
    files = sorted(xml_dir.glob("*.xml"))
    if not files:
        print(f"doc_enumerators.py: no Doxygen XML in {xml_dir}", file=sys.stderr)
        return 2
    missing, seen = [], set()
    for f in files:
        for enum in ET.parse(f).getroot().iter("memberdef"):
            if enum.get("kind") != "enum" or enum.get("prot", "public") != "public":
                continue
            loc = enum.find("location")
            where = f"{loc.get('file')}:{loc.get('line')}" if loc is not None else f.name
            for v in enum.findall("enumvalue"):
                seen.add((enum.findtext("name"), v.findtext("name")))
                if not described(v):
                    missing.append(f"{where}: enumerator {enum.findtext('name')}::{v.findtext('name')} is not documented")
    for m in sorted(set(missing)):
        print(m, file=sys.stderr)
    if missing:
        return 1
    print(f"doc_enumerators.py: {len(seen)} enumerators, all documented")
    return 0


if __name__ == "__main__":
    sys.exit(main())
