records:
- scenario: vi_d4_shared_slow.yaml
  fingerprint: 0078d3b046ef1f88
  point: standing
  limits:
    fx: 5.2079910060325565
    fz: 6.937178378867177
    ty: 3.3580693418654413
    ty_fx_fz: 2.7522833105031848
  source: exo-drake linearize --scenario vi_d4_shared_slow.yaml (in exo-drake reproduce
    at c53e6f8)
