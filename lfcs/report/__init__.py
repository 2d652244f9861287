"""The HTML deployment report (``lfcs report``), whole in one package.

:mod:`.model` is its plain data (inputs, sections, tables, figure specs); :mod:`.inputs` reads, checks and hashes the audit, evaluation, trajectory and
sign-off files; :mod:`.assemble` turns them into plain data (sections, tables,
figure specs); :mod:`.signoff` is its sign-off section; :mod:`.figures` draws
its pictures; :mod:`.html` writes the self-contained HTML (no script, images
inlined, no network at view time).

May import: the core, :mod:`lfcs.io` and the shared primitives.  Never
:mod:`lfcs.cli`, the plugin layer (:mod:`lfcs.plugins`) or pluggy.
"""
