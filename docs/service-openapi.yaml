openapi: 3.0.3
info:
  title: vmcs planning service
  version: "1"
  description: >
    `vmcs serve` (docs/service.md): maps kept loaded, OMPL plan queries, swarm missions.
    Every 4xx/5xx answer is an Error, the transport's own included (400 malformed, 408 a
    request not read whole within --read-timeout, 413, 431 headers over --max-header-bytes,
    503 more than --connections open). Request bodies are refused with 400 when they hold a
    field their schema does not list. Units: m, s. Positions are in the map's frame.
servers:
  - url: http://127.0.0.1:8080
security:
  - {}
  - bearer: []
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: Required on every route but /v1/health when the server has --token-file.
  schemas:
    Error:
      type: object
      required: [error]
      properties:
        error:
          type: object
          required: [status, field, message]
          properties:
            status: {type: integer}
            field: {type: string, description: the request field at fault (empty when none)}
            message: {type: string, description: "FIELD: expected ..., got ..."}
    Point:
      type: array
      items: {type: number}
      minItems: 3
      maxItems: 3
      description: "[x, y, z] in m, finite"
    PlanOptions:
      type: object
      properties:
        planner:
          type: string
          default: RRTConnect
          enum: [RRTConnect, RRT, RRTstar, InformedRRTstar, BITstar, PRM, PRMstar, LazyPRMstar]
        time_s: {type: number, default: 1.0, minimum: 0.001, description: "at most --max-plan-time"}
        radius_m: {type: number, default: 0.5, minimum: 0.001, maximum: 100}
        resolution_factor: {type: number, default: 0.5, minimum: 0.01, maximum: 10}
        simplify: {type: boolean, default: true}
        iteration_budget:
          type: integer
          minimum: 0
          maximum: 100000000
          default: 0
          description: planner iterations for solving and again for simplifying (0 = time_s alone)
        snap_m:
          type: number
          minimum: 0
          maximum: 10
          default: 0
          description: "a start or goal where the body does not fit moves to the nearest valid point within this distance, m (0: refused with 422)"
        params:
          type: object
          additionalProperties: {oneOf: [{type: number}, {type: string}, {type: boolean}]}
          description: OMPL planner parameters by name, each within the domain OMPL declares for it
        seed: {type: integer, minimum: 0, maximum: 9223372036854775807, default: 1}
    PlanRequest:
      allOf:
        - $ref: '#/components/schemas/PlanOptions'
        - type: object
          required: [map, from, to]
          properties:
            map: {type: string}
            from: {$ref: '#/components/schemas/Point'}
            to: {$ref: '#/components/schemas/Point'}
    PlanResult:
      type: object
      properties:
        solved: {type: boolean}
        status: {type: string}
        planning_time_s: {type: number}
        simplification_time_s: {type: number}
        path_length_m: {type: number}
        waypoints_m: {type: array, items: {$ref: '#/components/schemas/Point'}}
        snapped_from_m:
          description: "with snap_m > 0: where the start was moved to; null when it was used as given"
          oneOf: [{$ref: '#/components/schemas/Point'}, {type: 'null'}]
        snapped_to_m:
          description: "with snap_m > 0: where the goal was moved to; null when it was used as given"
          oneOf: [{$ref: '#/components/schemas/Point'}, {type: 'null'}]
    BatchRequest:
      allOf:
        - $ref: '#/components/schemas/PlanOptions'
        - type: object
          required: [map, queries]
          properties:
            map: {type: string}
            keep_roadmap: {type: boolean, default: true}
            queries:
              type: array
              minItems: 1
              description: "at most --max-batch; queries x time_s at most --request-timeout"
              items:
                type: object
                required: [from, to]
                properties:
                  from: {$ref: '#/components/schemas/Point'}
                  to: {$ref: '#/components/schemas/Point'}
    MapInfo:
      type: object
      properties:
        name: {type: string}
        file: {type: string}
        source: {type: string, enum: [map-dir, upload]}
        unknown: {type: string, enum: [occupied, free]}
        load_time_s: {type: number}
        frame: {type: string}
        tree_type: {type: string}
        resolution_m: {type: number}
        bounds_min_m: {$ref: '#/components/schemas/Point'}
        bounds_max_m: {$ref: '#/components/schemas/Point'}
        nodes: {type: integer}
        leaves: {type: integer}
        occupied_volume_m3: {type: number}
        free_volume_m3: {type: number}
        unknown_volume_m3: {type: number}
        occupancy_threshold: {type: number}
        grid_cells: {type: array, items: {type: integer}}
    Mission:
      type: object
      required: [id, state, submitted_at]
      properties:
        id: {type: string}
        state: {type: string, enum: [queued, running, cancelling, done, failed, cancelled, interrupted]}
        submitted_at: {type: string, format: date-time}
        started_at: {type: string, format: date-time, nullable: true}
        finished_at: {type: string, format: date-time, nullable: true}
        progress:
          type: object
          properties:
            sim_time_s: {type: number}
            timeout_s: {type: number}
            fraction: {type: number}
            delivered_load: {type: number}
            spawned_load: {type: number}
        summary: {type: object, description: the summary.json of vmcs run (docs/outputs.md)}
        error: {type: string}
  responses:
    Error:
      description: the request was refused; the body names the field
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
    Busy:
      description: a queue is full or the server is stopping; retry after Retry-After seconds
      headers:
        Retry-After: {schema: {type: integer}}
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
paths:
  /v1/health:
    get:
      summary: liveness
      security: [{}]
      responses:
        "200":
          description: ok
          content:
            application/json:
              schema:
                type: object
                properties:
                  status: {type: string}
                  version: {type: string}
                  uptime_s: {type: number}
                  maps_loaded: {type: integer}
                  workers: {type: integer}
                  queue_depth: {type: integer}
  /v1/maps:
    get:
      summary: loaded maps
      responses:
        "200":
          description: the maps
          content:
            application/json:
              schema:
                type: object
                properties:
                  maps: {type: array, items: {$ref: '#/components/schemas/MapInfo'}}
    post:
      summary: load a map of --map-dir by name, or upload one
      parameters:
        - {name: name, in: query, schema: {type: string}, description: "uploads: the map's name"}
        - {name: unknown, in: query, schema: {type: string, enum: [occupied, free]}, description: "uploads"}
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              required: [name]
              properties:
                name: {type: string, description: "NAME, NAME.bt or NAME.ot in --map-dir"}
                unknown: {type: string, enum: [occupied, free], default: occupied}
          application/octet-stream:
            schema: {type: string, format: binary, description: a .bt or .ot file}
      responses:
        "201":
          description: loaded (or already loaded with the same policy)
          content:
            application/json:
              schema: {$ref: '#/components/schemas/MapInfo'}
        "400": {$ref: '#/components/responses/Error'}
        "404": {$ref: '#/components/responses/Error'}
        "409": {$ref: '#/components/responses/Error'}
        "413": {$ref: '#/components/responses/Error'}
        "422": {$ref: '#/components/responses/Error'}
  /v1/maps/{name}:
    delete:
      summary: unload a map (and its roadmaps)
      parameters:
        - {name: name, in: path, required: true, schema: {type: string}}
      responses:
        "200": {description: unloaded}
        "404": {$ref: '#/components/responses/Error'}
  /v1/maps/{name}/query:
    post:
      summary: whether a body fits at a point of a loaded map, and if not why (vmcs map query --json)
      parameters:
        - {name: name, in: path, required: true, schema: {type: string}}
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [point]
              properties:
                point: {type: array, items: {type: number}, minItems: 3, maxItems: 3, description: "x, y, z in the map's frame, m"}
                radius_m: {type: number, minimum: 0.001, maximum: 100, default: 0.5}
            example: {point: [-3, 50, 25], radius_m: 0.5}
      responses:
        "200":
          description: the point's state
          content:
            application/json:
              schema:
                type: object
                properties:
                  map: {type: string}
                  point_m: {type: array, items: {type: number}}
                  cell: {type: string, enum: [free, occupied, unknown, outside]}
                  unknown: {type: string, enum: [occupied, free]}
                  clearance_m: {type: [number, "null"]}
                  wall_distance_m: {type: number}
                  radius_m: {type: number}
                  fits: {type: boolean}
                  problem: {type: string, enum: [none, not_finite, outside_box, crosses_box_wall, in_obstacle, in_unknown, too_close]}
                  reason: {type: string}
        "400": {$ref: '#/components/responses/Error'}
        "404": {$ref: '#/components/responses/Error'}
  /v1/plan:
    post:
      summary: one OMPL query
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/PlanRequest'}
      responses:
        "200":
          description: planned (solved or not)
          content:
            application/json:
              schema:
                allOf:
                  - $ref: '#/components/schemas/PlanResult'
                  - type: object
                    properties:
                      planner: {type: string}
                      map: {type: string}
                      seed: {type: integer}
                      time_budget_s: {type: number}
        "400": {$ref: '#/components/responses/Error'}
        "404": {$ref: '#/components/responses/Error'}
        "413": {$ref: '#/components/responses/Error'}
        "422": {$ref: '#/components/responses/Error'}
        "503": {$ref: '#/components/responses/Busy'}
        "504": {$ref: '#/components/responses/Error'}
  /v1/plan/batch:
    post:
      summary: many queries on one map; PRM, PRMstar and LazyPRMstar keep their roadmap
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/BatchRequest'}
      responses:
        "200":
          description: every query planned
          content:
            application/json:
              schema:
                type: object
                properties:
                  map: {type: string}
                  planner: {type: string}
                  seed: {type: integer}
                  solved: {type: integer}
                  queries: {type: integer}
                  total_time_s: {type: number}
                  results: {type: array, items: {$ref: '#/components/schemas/PlanResult'}}
                  roadmap:
                    nullable: true
                    type: object
                    properties:
                      kept: {type: boolean}
                      created: {type: boolean}
                      vertices_before: {type: integer}
                      vertices: {type: integer}
                      edges: {type: integer}
                      queries_served: {type: integer}
                      dropped: {type: boolean, description: grown past --max-roadmap-vertices and dropped}
        "400": {$ref: '#/components/responses/Error'}
        "404": {$ref: '#/components/responses/Error'}
        "422": {$ref: '#/components/responses/Error'}
        "503": {$ref: '#/components/responses/Busy'}
        "504": {$ref: '#/components/responses/Error'}
  /v1/missions:
    get:
      summary: the last 100 missions, newest first
      responses:
        "200":
          description: ids and states
          content:
            application/json:
              schema:
                type: object
                properties:
                  missions: {type: array, items: {$ref: '#/components/schemas/Mission'}}
    post:
      summary: queue a mission (a scenario; maps are names in --map-dir)
      requestBody:
        required: true
        content:
          application/yaml:
            schema: {type: string, description: docs/scenario-reference.md}
          application/json:
            schema: {type: object, description: docs/scenario-reference.md}
      responses:
        "202":
          description: queued
          content:
            application/json:
              schema:
                type: object
                properties:
                  id: {type: string}
                  state: {type: string}
                  href: {type: string}
        "400": {$ref: '#/components/responses/Error'}
        "413": {$ref: '#/components/responses/Error'}
        "503": {$ref: '#/components/responses/Busy'}
  /v1/missions/{id}:
    parameters:
      - {name: id, in: path, required: true, schema: {type: string}}
    get:
      summary: a mission's state, progress, summary or error
      responses:
        "200":
          description: the mission
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Mission'}
        "404": {$ref: '#/components/responses/Error'}
    delete:
      summary: cancel a queued or running mission
      responses:
        "202": {description: cancelling}
        "404": {$ref: '#/components/responses/Error'}
        "409": {$ref: '#/components/responses/Error'}
  /v1/missions/{id}/timeseries:
    get:
      summary: timeseries.csv of a done mission
      parameters:
        - {name: id, in: path, required: true, schema: {type: string}}
      responses:
        "200":
          description: the CSV (docs/outputs.md)
          content:
            text/csv:
              schema: {type: string}
        "404": {$ref: '#/components/responses/Error'}
        "409": {$ref: '#/components/responses/Error'}
  /v1/metrics:
    get:
      summary: Prometheus text format
      responses:
        "200":
          description: counters, the latency histogram, gauges
          content:
            text/plain:
              schema: {type: string}
