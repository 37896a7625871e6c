records:
- scenario: vi_d4_shared_slow.yaml
  fingerprint: e779ba84fa92f8ea
  point: standing
  limits:
    fx: 5.2079910060325565
    fz: 7.060022489525886
    ty: 3.3580693418654413
    ty_fx_fz: 2.7684342329009892
  source: exo-drake linearize --scenario vi_d4_shared_slow.yaml (in exo-drake reproduce;
    drake 1.58, SAP with sap_near_rigid_threshold 0)
