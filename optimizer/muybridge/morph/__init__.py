"""Chapter 9: variable morphologies (the VMS models of `muybridge.model.allometry`, spring-damper
coefficients for them, herds) and interspecies retargeting (horse -> dog hybrids)."""
