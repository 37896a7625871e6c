records:
- scenario: vi_d4_shared_slow.yaml
  fingerprint: 591ba8b9a7100189
  point: standing
  limits:
    fx: 5.2079910060325565
    fz: 6.937178378867177
    ty: 3.3580693418654413
    ty_fx_fz: 2.7522833105031848
  source: exo-drake linearize --scenario vi_d4_shared_slow.yaml (in exo-drake reproduce
    at c53e6f8)
