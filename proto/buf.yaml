# buf configuration for graspd's protos. Run from this folder: `npx buf lint` (npm @bufbuild/buf).
version: v2
modules:
  - path: .
lint:
  use:
    - STANDARD
    # Every element documented (the issue asks for unit, frame and default on every field).
    - COMMENTS
  # The service is named GraspPlanner (a noun naming what it does) rather than
  # GraspPlannerService; every service in graspd.v1 must end in "Planner".
  service_suffix: Planner
  ignore:
    # The upstream gRPC health checking protocol, copied verbatim: its names (HealthCheckRequest,
    # UNKNOWN = 0, service Health) are fixed by every health-checking client and predate buf's rules.
    - grpc/health/v1/health.proto
breaking:
  use:
    - FILE
