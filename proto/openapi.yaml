# The wire contract of iomd's REST API v1 (docs/design.md#rest-contract), as the daemon
# implements it. docs/api.md is the same contract for people.
#
# Form: plain block-style YAML. Under `paths:` every route is a line
# "  /path:" (two spaces) and every method a line "    get:" (four spaces);
# tests/contract reads them with a line scanner and checks them against a
# running iomd and server/api/routes.cc. Keep that form.
openapi: 3.0.3
info:
  title: IOM memory daemon (iomd)
  version: "v1"
  description: >-
    Instance-oriented procedure memory for robots. Before an encounter a
    robot sends the first camera frame and gets the procedure stored for
    the recognised object instance (or the task's uncovering probe); after
    it, the robot posts what happened and the daemon distils and stores the
    de-redundified procedure. Every response carries X-Request-ID; every
    error has the body of components.schemas.Error. With tokens configured
    every route except /healthz and /readyz needs "Authorization: Bearer
    <token>" with at least the scope named in the route's description
    (read < write < admin).
  license:
    name: see the repository
servers:
  - url: http://127.0.0.1:8080
security:
  - bearer: []
tags:
  - name: memory
    description: recall and encounters
  - name: instances
    description: inspection and administration of stored instances
  - name: tasks
    description: the task catalog
  - name: service
    description: probes, version, metrics, backup
  - name: mcp
    description: the Model Context Protocol endpoint for LLM agents (docs/api.md#mcp)
  - name: inspection
    description: the operator's view (docs/ui.md) - recall log, key views, labels, overview, the /ui/ page
paths:
  /v1/recall:
    post:
      tags: [memory]
      operationId: recall
      summary: Recognise the instance in an image and answer its procedure
      description: >-
        Scope write. The key is, in order of precedence, object_key, a QR
        code found in the image, the image's appearance. A hit answers the
        instance's stored procedure for the task (kind "recalled"); a miss,
        or a hit on an instance without a procedure for the task, answers
        the task's first uncovering probe (kind "probe"). Every recall is
        recorded; pass recall_id to the encounter that follows. Safe to
        retry (a repeat records one more recall).
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: "#/components/schemas/RecallRequest"
          multipart/form-data:
            schema:
              $ref: "#/components/schemas/RecallForm"
      responses:
        "200":
          description: the recall
          headers:
            X-Request-ID:
              $ref: "#/components/headers/X-Request-ID"
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/RecallResult"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthenticated"
        "403":
          $ref: "#/components/responses/PermissionDenied"
        "413":
          $ref: "#/components/responses/PayloadTooLarge"
        "415":
          $ref: "#/components/responses/UnsupportedMedia"
        "422":
          $ref: "#/components/responses/Unprocessable"
        "429":
          $ref: "#/components/responses/TooManyRequests"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/encounters:
    post:
      tags: [memory]
      operationId: postEncounter
      summary: Record an encounter and distil the instance's procedure
      description: >-
        Scope write. Stored durably before the answer. The instance is the
        one named by instance_id, else the recall's hit, else the one
        object_key or a QR code in first_frame names, else the one
        recognised in first_frame; failing all, a new instance keyed on
        first_frame (and object_key). With operations and outcomes the rule
        distiller runs at once (distillation "done"); with only frames or
        actions and a VLM configured a durable job is queued ("pending").
        Every frame may become a key view of the instance; the frames the
        answer does not need are keyed after it by a durable job
        (key_views_pending). A repeated idempotency_key (body field, or the Idempotency-Key
        header when the body has none) answers 200 with the first post's
        result and "replayed": true.
      parameters:
        - name: Idempotency-Key
          in: header
          required: false
          description: used when the body has no idempotency_key
          schema:
            type: string
            maxLength: 256
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: "#/components/schemas/EncounterRequest"
      responses:
        "201":
          description: a new encounter
          headers:
            Location:
              description: /v1/encounters/{encounter_id}
              schema:
                type: string
            X-Request-ID:
              $ref: "#/components/headers/X-Request-ID"
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/EncounterResult"
        "200":
          description: the idempotency key was seen before; the first post's result
          headers:
            Location:
              description: /v1/encounters/{encounter_id}
              schema:
                type: string
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/EncounterResult"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthenticated"
        "403":
          $ref: "#/components/responses/PermissionDenied"
        "409":
          $ref: "#/components/responses/Conflict"
        "411":
          $ref: "#/components/responses/LengthRequired"
        "413":
          $ref: "#/components/responses/PayloadTooLarge"
        "415":
          $ref: "#/components/responses/UnsupportedMedia"
        "422":
          $ref: "#/components/responses/Unprocessable"
        "503":
          $ref: "#/components/responses/Unavailable"
        "507":
          $ref: "#/components/responses/InsufficientStorage"
  /v1/encounters/{id}:
    get:
      tags: [memory]
      operationId: getEncounter
      summary: One stored encounter (without its images), with its distillation
      description: Scope read.
      parameters:
        - $ref: "#/components/parameters/Id"
      responses:
        "200":
          description: the encounter
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Encounter"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthenticated"
        "404":
          $ref: "#/components/responses/NotFound"
  /v1/instances:
    get:
      tags: [instances]
      operationId: listInstances
      summary: Instances, oldest first, one page at a time
      description: >-
        Scope read. With task, only instances with a procedure or an
        encounter for that task; with label, only those whose label
        contains it (ASCII case-insensitive). next_cursor is null on the
        last page.
      parameters:
        - name: task
          in: query
          required: false
          schema:
            type: string
        - name: label
          in: query
          required: false
          description: a substring of the label
          schema:
            type: string
        - name: limit
          in: query
          required: false
          schema:
            type: integer
            minimum: 1
            maximum: 1000
            default: 100
        - name: cursor
          in: query
          required: false
          description: a previous page's next_cursor
          schema:
            type: string
      responses:
        "200":
          description: one page
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/InstancePage"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthenticated"
  /v1/instances/{id}:
    get:
      tags: [instances]
      operationId: getInstance
      summary: One instance with its current procedure per task
      description: Scope read.
      parameters:
        - $ref: "#/components/parameters/Id"
      responses:
        "200":
          description: the instance
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Instance"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthenticated"
        "404":
          $ref: "#/components/responses/NotFound"
    patch:
      tags: [inspection]
      operationId: patchInstance
      summary: Set or clear the instance's label
      description: >-
        Scope write. The body holds only label: a string of 1-256 bytes, or
        null to clear it. Answers the instance as GET does. The label is
        the operator's name for the object; recall never reads it.
      parameters:
        - $ref: "#/components/parameters/Id"
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: "#/components/schemas/InstancePatch"
      responses:
        "200":
          description: the instance with its new label
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Instance"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthenticated"
        "403":
          $ref: "#/components/responses/PermissionDenied"
        "404":
          $ref: "#/components/responses/NotFound"
        "415":
          $ref: "#/components/responses/UnsupportedMedia"
    delete:
      tags: [instances]
      operationId: deleteInstance
      summary: Forget an instance, its keys, key views and procedures
      description: Scope admin.
      parameters:
        - $ref: "#/components/parameters/Id"
      responses:
        "204":
          description: deleted
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthenticated"
        "403":
          $ref: "#/components/responses/PermissionDenied"
        "404":
          $ref: "#/components/responses/NotFound"
  /v1/instances/{id}/image:
    get:
      tags: [instances]
      operationId: getInstanceImage
      summary: The instance's first key view
      description: >-
        Scope read. 404 also when the instance has no key view (it was only
        ever named by object_key).
      parameters:
        - $ref: "#/components/parameters/Id"
      responses:
        "200":
          description: the key view
          content:
            image/jpeg:
              schema:
                type: string
                format: binary
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthenticated"
        "404":
          $ref: "#/components/responses/NotFound"
  /v1/instances/{id}/history:
    get:
      tags: [instances]
      operationId: getHistory
      summary: Procedure changes of an instance, oldest first, with reasons
      description: Scope read.
      parameters:
        - $ref: "#/components/parameters/Id"
        - name: task
          in: query
          required: false
          schema:
            type: string
      responses:
        "200":
          description: the history
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/History"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthenticated"
        "404":
          $ref: "#/components/responses/NotFound"
  /v1/instances/{id}/procedures/{task}:
    put:
      tags: [instances]
      operationId: overrideProcedure
      summary: Manually set an instance's procedure for a task
      description: >-
        Scope write. The procedure must use the task's operations (else 422)
        and reach the goal from at least one hidden state. Clears the
        instance's ambiguity flag for the task; the change is recorded in
        the history with source "manual".
      parameters:
        - $ref: "#/components/parameters/Id"
        - name: task
          in: path
          required: true
          schema:
            type: string
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: "#/components/schemas/ProcedureOverride"
      responses:
        "200":
          description: the stored procedure
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/StoredProcedure"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthenticated"
        "403":
          $ref: "#/components/responses/PermissionDenied"
        "404":
          $ref: "#/components/responses/NotFound"
        "422":
          $ref: "#/components/responses/Unprocessable"
  /v1/instances/{id}/key_views:
    get:
      tags: [inspection]
      operationId: listKeyViews
      summary: The instance's key views, oldest first, without images
      description: Scope read. Each view's JPEG is at .../key_views/{view}/image.
      parameters:
        - $ref: "#/components/parameters/Id"
      responses:
        "200":
          description: the key views
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/KeyViewList"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthenticated"
        "404":
          $ref: "#/components/responses/NotFound"
  /v1/instances/{id}/key_views/{view}/image:
    get:
      tags: [inspection]
      operationId: getKeyViewImage
      summary: One key view as image/jpeg
      description: >-
        Scope read. The stored thumbnail the view was computed from (the
        frame, or its region, longest side bounded). 404 when the view is
        not the instance's or was stored without an image.
      parameters:
        - $ref: "#/components/parameters/Id"
        - name: view
          in: path
          required: true
          description: a key_view_id from .../key_views
          schema:
            type: integer
            format: int64
            minimum: 1
      responses:
        "200":
          description: the key view
          content:
            image/jpeg:
              schema:
                type: string
                format: binary
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthenticated"
        "404":
          $ref: "#/components/responses/NotFound"
  /v1/recalls:
    get:
      tags: [inspection]
      operationId: listRecalls
      summary: Recent recalls, newest first, with evidence and resolution
      description: >-
        Scope read. Every recall is logged with its answer, confidence,
        candidates (with the evidence behind each score) and, once the
        robot posted an encounter with its recall_id, the instance that
        encounter resolved to: a hit whose encounter resolved to another
        instance is a false hit. next_cursor is null on the last page.
      parameters:
        - name: limit
          in: query
          required: false
          schema:
            type: integer
            minimum: 1
            maximum: 1000
            default: 50
        - name: cursor
          in: query
          required: false
          description: a previous page's next_cursor
          schema:
            type: string
        - name: hit
          in: query
          required: false
          description: only hits (true) or only misses (false)
          schema:
            type: string
            enum: ["true", "false"]
        - name: instance_id
          in: query
          required: false
          description: only recalls answered with or resolved to this instance
          schema:
            type: integer
            format: int64
            minimum: 1
      responses:
        "200":
          description: one page
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/RecallPage"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthenticated"
  /v1/recalls/{id}:
    get:
      tags: [inspection]
      operationId: getRecall
      summary: One logged recall
      description: Scope read.
      parameters:
        - $ref: "#/components/parameters/Id"
      responses:
        "200":
          description: the recall
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/LoggedRecall"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthenticated"
        "404":
          $ref: "#/components/responses/NotFound"
  /v1/overview:
    get:
      tags: [inspection]
      operationId: overview
      summary: Job queue, store size, recognition index, VLM client state, counters
      description: >-
        Scope read. The health page's data in one JSON answer: readiness,
        jobs by state, the database size and schema version, instances in
        the recognition index, the VLM client (circuit breaker state,
        calls, failures by kind) and the memory's counters since start.
      responses:
        "200":
          description: the overview
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Overview"
        "401":
          $ref: "#/components/responses/Unauthenticated"
  /ui:
    get:
      tags: [inspection]
      operationId: uiRedirect
      summary: Redirects to /ui/, the operator's web view (docs/ui.md); never needs a token
      description: >-
        GET /ui/ (with the trailing slash, which OpenAPI path linting does
        not allow to be listed as a path of its own) answers the page,
        index.html; its modules and style are under /ui/{file}. The files
        are compiled into iomd and hold no data: the page reads the v1
        routes with the operator's token, sent as a header. Every answer
        carries Content-Security-Policy (default-src 'none'; script-src
        'self'; style-src 'self'; img-src 'self' blob:; connect-src 'self';
        base-uri 'none'; form-action 'none'; frame-ancestors 'none'),
        X-Content-Type-Options nosniff, an ETag (If-None-Match answers 304)
        and Cache-Control no-cache.
      security: []
      responses:
        "308":
          description: Location /ui/
  /ui/{file}:
    get:
      tags: [inspection]
      operationId: uiFile
      summary: One static file of the web view (JavaScript module, CSS)
      security: []
      parameters:
        - name: file
          in: path
          required: true
          schema:
            type: string
      responses:
        "200":
          description: the file
          content:
            text/javascript:
              schema:
                type: string
            text/css:
              schema:
                type: string
        "304":
          description: unchanged (If-None-Match matched the ETag)
        "404":
          $ref: "#/components/responses/NotFound"
  /v1/tasks:
    get:
      tags: [tasks]
      operationId: listTasks
      summary: The task catalog
      description: Scope read.
      responses:
        "200":
          description: every task
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/TaskList"
        "401":
          $ref: "#/components/responses/Unauthenticated"
  /v1/tasks/{name}:
    get:
      tags: [tasks]
      operationId: getTask
      summary: One task model, with κ(s) for each hidden state
      description: Scope read.
      parameters:
        - $ref: "#/components/parameters/Name"
      responses:
        "200":
          description: the task
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/TaskView"
        "401":
          $ref: "#/components/responses/Unauthenticated"
        "404":
          $ref: "#/components/responses/NotFound"
    put:
      tags: [tasks]
      operationId: putTask
      summary: Register or replace a task (stored; survives restarts)
      description: >-
        Scope admin. The body is a task model (docs/tasks.md); its name, if
        given, must equal the path's (else 422). A malformed model (not an
        object, a missing or unknown field, a wrong type) answers 400; wrong
        values (an op a procedure lacks, an unreachable goal) answer 422.
      parameters:
        - $ref: "#/components/parameters/Name"
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: "#/components/schemas/Task"
      responses:
        "200":
          description: the task as now registered
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/TaskView"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthenticated"
        "403":
          $ref: "#/components/responses/PermissionDenied"
        "413":
          $ref: "#/components/responses/PayloadTooLarge"
        "422":
          $ref: "#/components/responses/Unprocessable"
  /v1/admin/backup:
    post:
      tags: [service]
      operationId: backup
      summary: Write a consistent copy of the database on the daemon's host
      description: >-
        Scope admin. The copy goes to <data-dir>/backups/iom-<unix ms>.db.
        The body is ignored (send {} or nothing, with a Content-Length).
      requestBody:
        required: false
        content:
          application/json:
            schema:
              type: object
      responses:
        "201":
          description: the backup file
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Backup"
        "401":
          $ref: "#/components/responses/Unauthenticated"
        "403":
          $ref: "#/components/responses/PermissionDenied"
        "411":
          $ref: "#/components/responses/LengthRequired"
        "503":
          $ref: "#/components/responses/Unavailable"
        "507":
          $ref: "#/components/responses/InsufficientStorage"
  /healthz:
    get:
      tags: [service]
      operationId: health
      summary: Liveness; never needs a token
      security: []
      responses:
        "200":
          description: the process answers
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Probe"
  /readyz:
    get:
      tags: [service]
      operationId: ready
      summary: Readiness (store open, migrations applied, recognition index complete, serving); never needs a token
      description: >-
        503 while the recognition index is rebuilt in the background (no
        usable saved index); error.message then says why.
      security: []
      responses:
        "200":
          description: ready
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Probe"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/version:
    get:
      tags: [service]
      operationId: version
      summary: Versions of the daemon, API and schema
      description: Scope read.
      responses:
        "200":
          description: versions
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Version"
        "401":
          $ref: "#/components/responses/Unauthenticated"
  /metrics:
    get:
      tags: [service]
      operationId: metrics
      summary: Prometheus text exposition
      description: Scope read (a scraper sends a bearer token when tokens are configured).
      responses:
        "200":
          description: metrics
          content:
            text/plain:
              schema:
                type: string
        "401":
          $ref: "#/components/responses/Unauthenticated"
  /mcp:
    post:
      tags: [mcp]
      operationId: mcp
      summary: Model Context Protocol (Streamable HTTP transport, JSON-RPC 2.0)
      description: >-
        Scope read; the tools recall and post_encounter need write (a read
        token gets them as a tool error, isError). One JSON-RPC 2.0 message
        per POST (no batches); methods initialize, ping, tools/list and
        tools/call, protocol revisions 2025-11-25, 2025-06-18 and 2025-03-26.
        Every request is answered with one application/json body, no SSE
        stream; no session is kept (no Mcp-Session-Id is issued), so GET and
        DELETE /mcp answer 405. The tools are recall, post_encounter,
        get_instance, list_instances and list_tasks: their arguments are the
        bodies of the REST routes they stand for and their structured
        content the REST answers (tools/list gives each one's JSON Schemas).
        The body cap, token and work-slot limits are the REST ones and apply
        before the body is read (413, 401, 503 with the REST error body).
      parameters:
        - name: MCP-Protocol-Version
          in: header
          required: false
          description: >-
            the negotiated revision, sent after initialize; an unsupported
            one is 400. Absent, 2025-03-26 is assumed.
          schema:
            type: string
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: "#/components/schemas/JsonRpcMessage"
      responses:
        "200":
          description: >-
            the JSON-RPC response to a request: a result, or an error for an
            unknown method (-32601) or bad params (-32602)
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/JsonRpcResponse"
        "202":
          description: a notification or a response was accepted (no body)
        "400":
          description: >-
            not JSON (-32700), not one JSON-RPC request (-32600), an
            unsupported MCP-Protocol-Version, an Accept without
            application/json, a Content-Type other than JSON
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/JsonRpcResponse"
        "401":
          $ref: "#/components/responses/Unauthenticated"
        "403":
          description: >-
            an Origin of another site than the Host (a browser page; a
            JSON-RPC error), or a token without scope read (the REST error)
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/JsonRpcResponse"
        "411":
          $ref: "#/components/responses/LengthRequired"
        "413":
          $ref: "#/components/responses/PayloadTooLarge"
        "415":
          $ref: "#/components/responses/UnsupportedMedia"
        "503":
          $ref: "#/components/responses/Unavailable"
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: >-
        Per-robot tokens with scope read, write or admin (iomd
        --tokens-file, IOM_TOKENS). Failed authentications beyond a per
        address rate answer 429.
  parameters:
    Id:
      name: id
      in: path
      required: true
      description: a positive decimal id (else 400)
      schema:
        type: integer
        format: int64
        minimum: 1
    Name:
      name: name
      in: path
      required: true
      description: >-
        task name: 1-64 of lower-case letters, digits, "_" and "-" (the
        task parser's rule; GET of any other name is 404)
      schema:
        type: string
        pattern: "^[a-z0-9_-]{1,64}$"
  headers:
    X-Request-ID:
      description: on every response; also in error bodies and the access log
      schema:
        type: string
    Retry-After:
      description: seconds to wait before retrying
      schema:
        type: integer
  responses:
    BadRequest:
      description: >-
        malformed (bad JSON, wrong type, bad base64, unknown field, bad id,
        a string over its maxLength)
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    Unauthenticated:
      description: no or invalid bearer token (with WWW-Authenticate)
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    PermissionDenied:
      description: the token's scope is too low for the route
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    NotFound:
      description: no such encounter, instance or task
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    Conflict:
      description: state conflict (an idempotency key used for another task)
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    LengthRequired:
      description: a body without Content-Length (chunked bodies are refused)
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    PayloadTooLarge:
      description: >-
        the body, a decoded image, or a count (frames, operations,
        conditioned_on, actions steps) over its limit. An over-long string
        is a 400, not a 413.
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    UnsupportedMedia:
      description: not JSON (or multipart on /v1/recall), not a JPEG/PNG image, or a compressed body
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    Unprocessable:
      description: valid JSON with wrong values (unknown task, an op the task lacks, unknown recall_id)
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    TooManyRequests:
      description: too many failed authentications from this address
      headers:
        Retry-After:
          $ref: "#/components/headers/Retry-After"
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    Unavailable:
      description: overloaded or not ready; retry after Retry-After
      headers:
        Retry-After:
          $ref: "#/components/headers/Retry-After"
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
    InsufficientStorage:
      description: the disk is full or a write failed
      content:
        application/json:
          schema:
            $ref: "#/components/schemas/Error"
  schemas:
    Error:
      type: object
      required: [error]
      properties:
        error:
          type: object
          required: [code, message, request_id]
          properties:
            code:
              type: string
              enum:
                - invalid_argument
                - unauthenticated
                - permission_denied
                - not_found
                - conflict
                - failed_precondition
                - length_required
                - payload_too_large
                - unsupported_media_type
                - unprocessable
                - resource_exhausted
                - unavailable
                - deadline_exceeded
                - insufficient_storage
                - data_loss
                - internal
            message:
              type: string
            request_id:
              type: string
    Procedure:
      type: array
      description: operation names of the task, in order
      items:
        type: string
    Image:
      description: a JPEG or PNG file (checked by magic bytes), base64 (RFC 4648 with padding)
      oneOf:
        - type: object
          required: [data]
          additionalProperties: false
          properties:
            data:
              type: string
              format: byte
            content_type:
              type: string
              description: informational; the bytes decide
        - type: string
          format: byte
    Region:
      description: >-
        Where in the frame the object is, when the robot already knows (a
        detector's box, a segmentation mask); the key is computed on it.
        Exactly one of box and mask. Outside the frame, empty, or a mask
        that is not a PNG of the frame's size: 400 naming the field
        ("region.box.width").
      type: object
      additionalProperties: false
      properties:
        box:
          type: object
          description: pixels of the frame as sent; fractions widen to whole pixels
          required: [x, y, width, height]
          additionalProperties: false
          properties:
            x:
              type: number
              minimum: 0
            y:
              type: number
              minimum: 0
            width:
              type: number
              exclusiveMinimum: true
              minimum: 0
            height:
              type: number
              exclusiveMinimum: true
              minimum: 0
        mask:
          description: a PNG of the frame's size, nonzero where the object is
          allOf:
            - $ref: "#/components/schemas/Image"
    RegionImage:
      description: an Image that may carry the Region of the frame it shows
      oneOf:
        - type: object
          required: [data]
          additionalProperties: false
          properties:
            data:
              type: string
              format: byte
            content_type:
              type: string
              description: informational; the bytes decide
            region:
              $ref: "#/components/schemas/Region"
        - type: string
          format: byte
    QrMode:
      type: string
      description: >-
        whether to look for a QR code in the frames (auto: only where one is
        plausible); the deployment's default when absent
      enum: [never, auto, always]
    ExecutedOp:
      type: object
      required: [op]
      additionalProperties: false
      properties:
        op:
          type: string
        outcome:
          type: string
          enum: [succeeded, failed, unknown]
          default: unknown
    RecallRequest:
      type: object
      required: [task]
      additionalProperties: false
      description: >-
        image (or images) is required unless object_key is given. image,
        region and images together carry at most --max-recall-frames frames
        (default 3; more: 413); without image, images[0] takes its place.
      properties:
        task:
          type: string
          maxLength: 256
        image:
          $ref: "#/components/schemas/RegionImage"
        region:
          $ref: "#/components/schemas/Region"
        images:
          type: array
          description: earlier frames of the same approach; the evidence is fused across all frames
          items:
            $ref: "#/components/schemas/RegionImage"
        qr:
          $ref: "#/components/schemas/QrMode"
        robot_id:
          type: string
          maxLength: 256
        object_key:
          type: string
          maxLength: 256
    RecallForm:
      type: object
      required: [task]
      description: >-
        curl -F task=microwave -F image=@frame.jpg [-F images=@earlier.jpg]
        [-F 'region={"box": {...}}'] [-F qr=never]; any other field is a 400
      properties:
        task:
          type: string
        image:
          type: string
          format: binary
        images:
          type: array
          items:
            type: string
            format: binary
        region:
          type: string
          description: the Region of image, as JSON text
        qr:
          $ref: "#/components/schemas/QrMode"
        robot_id:
          type: string
        object_key:
          type: string
    Candidate:
      type: object
      required: [instance_id, score]
      properties:
        instance_id:
          type: integer
          format: int64
        score:
          type: number
    RecallResult:
      type: object
      required: [recall_id, task, hit, instance_id, procedure, kind, confidence, candidates, key_source, ambiguous, reason]
      properties:
        recall_id:
          type: integer
          format: int64
        task:
          type: string
        hit:
          type: boolean
        instance_id:
          type: integer
          format: int64
          nullable: true
        procedure:
          $ref: "#/components/schemas/Procedure"
        kind:
          type: string
          enum: [recalled, probe]
        confidence:
          type: number
        candidates:
          type: array
          items:
            $ref: "#/components/schemas/Candidate"
        key_source:
          type: string
          enum: [object_key, qr, appearance, none]
        frames:
          type: integer
          description: the frames the recall carried (0 with object_key alone)
        ambiguous:
          type: boolean
          description: the key is perceptually aliased (repeated contradictions)
        reason:
          type: string
        verifier:
          type: object
          description: present when a VLM verified the shortlist
          properties:
            used:
              type: string
            status:
              type: string
              enum: [ok, fallback]
            choice:
              description: the chosen instance id, or "none"
            detail:
              type: string
    EncounterRequest:
      type: object
      required: [task, success]
      additionalProperties: false
      description: first_frame is required unless recall_id, instance_id or object_key identifies the instance
      properties:
        task:
          type: string
          maxLength: 256
        robot_id:
          type: string
          maxLength: 256
        recall_id:
          type: integer
          format: int64
        instance_id:
          type: integer
          format: int64
        object_key:
          type: string
          maxLength: 256
        idempotency_key:
          type: string
          maxLength: 256
        first_frame:
          $ref: "#/components/schemas/RegionImage"
        region:
          $ref: "#/components/schemas/Region"
        frames:
          type: array
          maxItems: 32
          description: more frames; each may become a key view of the instance
          items:
            $ref: "#/components/schemas/RegionImage"
        qr:
          $ref: "#/components/schemas/QrMode"
        operations:
          type: array
          maxItems: 256
          items:
            $ref: "#/components/schemas/ExecutedOp"
        actions:
          type: array
          maxItems: 20000
          items:
            type: array
            maxItems: 64
            items:
              type: number
        success:
          type: boolean
        conditioned_on:
          $ref: "#/components/schemas/Procedure"
    SelfCorrection:
      type: object
      properties:
        previous:
          $ref: "#/components/schemas/Procedure"
        replaced:
          type: boolean
          description: false when the contradiction was recorded but the procedure kept
        reason:
          type: string
    EncounterResult:
      type: object
      required: [encounter_id, instance_id, distillation, procedure]
      description: >-
        A replayed answer (200) has encounter_id, instance_id, distillation,
        procedure, detail and replayed only.
      properties:
        encounter_id:
          type: integer
          format: int64
        instance_id:
          type: integer
          format: int64
          nullable: true
        created_instance:
          type: boolean
        resolved_by:
          type: string
          enum: [instance_id, recall, object_key, qr, appearance, new]
        distillation:
          type: string
          enum: [done, pending, failed, skipped]
        procedure:
          type: array
          allOf:
            - $ref: "#/components/schemas/Procedure"
          nullable: true
        detail:
          type: string
        key_view_added:
          type: boolean
          description: first_frame became a key view before the answer
        key_views_pending:
          type: integer
          description: frames queued to be keyed after the answer (each may become a key view)
        self_correction:
          type: object
          allOf:
            - $ref: "#/components/schemas/SelfCorrection"
          nullable: true
        ambiguous:
          type: boolean
        replayed:
          type: boolean
    Job:
      type: object
      properties:
        id:
          type: integer
          format: int64
        state:
          type: string
          enum: [queued, running, done, failed]
        attempts:
          type: integer
        next_run_at:
          type: string
          format: date-time
        last_error:
          type: string
    Encounter:
      type: object
      required: [encounter_id, task, distillation]
      properties:
        encounter_id:
          type: integer
          format: int64
        task:
          type: string
        robot_id:
          type: string
        recall_id:
          type: integer
          format: int64
          nullable: true
        instance_id:
          type: integer
          format: int64
          nullable: true
        operations:
          type: array
          items:
            $ref: "#/components/schemas/ExecutedOp"
        success:
          type: boolean
        conditioned_on:
          type: array
          allOf:
            - $ref: "#/components/schemas/Procedure"
          nullable: true
        frame_count:
          type: integer
          description: first_frame plus frames
        action_count:
          type: integer
          description: present when actions were posted
        distillation:
          type: string
          enum: [done, pending, failed, skipped]
        procedure:
          type: array
          allOf:
            - $ref: "#/components/schemas/Procedure"
          nullable: true
        detail:
          type: string
        idempotency_key:
          type: string
        job:
          $ref: "#/components/schemas/Job"
        key_view_job:
          type: object
          description: present when frames were queued to be keyed after the answer
          properties:
            id:
              type: integer
              format: int64
            state:
              type: string
              enum: [queued, running, done, failed]
            attempts:
              type: integer
        created_at:
          type: string
          format: date-time
        updated_at:
          type: string
          format: date-time
    InstanceSummary:
      type: object
      required: [instance_id, procedures]
      properties:
        instance_id:
          type: integer
          format: int64
        label:
          type: string
          nullable: true
        created_at:
          type: string
          format: date-time
        updated_at:
          type: string
          format: date-time
        procedures:
          type: object
          description: task name to its current procedure
          additionalProperties:
            $ref: "#/components/schemas/Procedure"
        sources:
          type: object
          description: task name to who produced its procedure
          additionalProperties:
            type: string
            enum: [rule, vlm, manual]
        encounters:
          type: integer
          description: number of encounters with this instance
        ambiguous:
          type: boolean
          description: some task's key is marked ambiguous
    InstancePage:
      type: object
      required: [data, next_cursor]
      properties:
        data:
          type: array
          items:
            $ref: "#/components/schemas/InstanceSummary"
        next_cursor:
          type: string
          nullable: true
    StoredProcedure:
      type: object
      required: [procedure, source, version, updated_at]
      properties:
        procedure:
          $ref: "#/components/schemas/Procedure"
        source:
          type: string
          enum: [rule, vlm, manual]
        version:
          type: integer
        updated_at:
          type: string
          format: date-time
        contradictions:
          type: integer
        ambiguous:
          type: boolean
        model:
          type: string
          description: the VLM model, for source vlm
        state:
          type: object
          description: the distilled hidden state (start and left), when known
        recalled:
          allOf:
            - $ref: "#/components/schemas/Procedure"
          description: >-
            what a recall answers now (differs from procedure when task
            variables persist between encounters); GET /v1/instances/{id} only
    Instance:
      type: object
      required: [instance_id, created_at, procedures, encounters]
      properties:
        instance_id:
          type: integer
          format: int64
        label:
          type: string
          nullable: true
        created_at:
          type: string
          format: date-time
        updated_at:
          type: string
          format: date-time
        procedures:
          type: object
          additionalProperties:
            $ref: "#/components/schemas/StoredProcedure"
        encounters:
          type: integer
          description: number of encounters with this instance
        recent_encounters:
          type: array
          description: the latest encounter ids, at most 10
          items:
            type: integer
            format: int64
        key_views:
          type: integer
        explicit_keys:
          type: array
          items:
            type: object
            properties:
              kind:
                type: string
                enum: [object_key, qr]
              value:
                type: string
        ambiguous:
          type: boolean
    HistoryEntry:
      type: object
      required: [version, task, procedure, source, reason, created_at]
      properties:
        version:
          type: integer
        task:
          type: string
        procedure:
          $ref: "#/components/schemas/Procedure"
        previous:
          type: array
          allOf:
            - $ref: "#/components/schemas/Procedure"
          nullable: true
        source:
          type: string
          enum: [rule, vlm, manual]
        reason:
          type: string
        encounter_id:
          type: integer
          format: int64
          nullable: true
        model:
          type: string
        created_at:
          type: string
          format: date-time
    History:
      type: object
      required: [instance_id, data]
      properties:
        instance_id:
          type: integer
          format: int64
        data:
          type: array
          items:
            $ref: "#/components/schemas/HistoryEntry"
    InstancePatch:
      type: object
      required: [label]
      additionalProperties: false
      properties:
        label:
          type: string
          nullable: true
          minLength: 1
          maxLength: 256
    KeyView:
      type: object
      required: [key_view_id, created_at]
      properties:
        key_view_id:
          type: integer
          format: int64
        encounter_id:
          type: integer
          format: int64
          nullable: true
        frame_index:
          type: integer
          nullable: true
          description: which of the encounter's frames (0 the first)
        created_at:
          type: string
          format: date-time
    KeyViewList:
      type: object
      required: [instance_id, data]
      properties:
        instance_id:
          type: integer
          format: int64
        data:
          type: array
          items:
            $ref: "#/components/schemas/KeyView"
    CandidateEvidence:
      type: object
      required: [instance_id, score]
      properties:
        instance_id:
          type: integer
          format: int64
        score:
          type: number
        global_similarity:
          type: number
        inliers:
          type: integer
        inlier_area:
          type: number
        hue_similarity:
          type: number
    LoggedRecall:
      type: object
      required: [recall_id, task, hit, kind, instance_id, procedure, confidence, reason, candidates, evidence, encounter_id, resolved_instance_id, created_at]
      properties:
        recall_id:
          type: integer
          format: int64
        task:
          type: string
        robot_id:
          type: string
        hit:
          type: boolean
        kind:
          type: string
          enum: [recalled, probe]
        instance_id:
          type: integer
          format: int64
          nullable: true
          description: the instance the recall answered with (kept after deletion)
        procedure:
          $ref: "#/components/schemas/Procedure"
        confidence:
          type: number
        reason:
          type: string
        candidates:
          type: array
          description: best first; the evidence fields are absent on recalls logged before schema 3
          items:
            $ref: "#/components/schemas/CandidateEvidence"
        evidence:
          type: object
          description: >-
            key_source (object_key, qr, appearance, none), frames, ambiguous,
            and verifier (the VLM's verdict) when one ran; empty on recalls
            logged before schema 3
        encounter_id:
          type: integer
          format: int64
          nullable: true
          description: the first encounter posted with this recall_id
        resolved_instance_id:
          type: integer
          format: int64
          nullable: true
          description: the instance that encounter resolved to
        created_at:
          type: string
          format: date-time
    RecallPage:
      type: object
      required: [data, next_cursor]
      properties:
        data:
          type: array
          items:
            $ref: "#/components/schemas/LoggedRecall"
        next_cursor:
          type: string
          nullable: true
    Overview:
      type: object
      required: [ready, jobs, store, instances_indexed, tasks, vlm, counters]
      properties:
        ready:
          type: boolean
        jobs:
          type: object
          required: [queued, running, done, failed]
          properties:
            queued:
              type: integer
            running:
              type: integer
            done:
              type: integer
            failed:
              type: integer
        store:
          type: object
          required: [bytes, schema_version]
          properties:
            bytes:
              type: integer
              description: database file plus WAL
            schema_version:
              type: integer
        instances_indexed:
          type: integer
        tasks:
          type: integer
        vlm:
          type: object
          required: [configured]
          description: without a VLM only configured (false)
          properties:
            configured:
              type: boolean
            model:
              type: string
            breaker:
              type: string
              enum: [closed, open, half_open]
            breaker_opened:
              type: integer
            calls:
              type: integer
            successes:
              type: integer
            attempts:
              type: integer
            retries:
              type: integer
            in_flight:
              type: integer
            waiting:
              type: integer
            failures:
              type: object
              description: failure kind (connect, timeout, http_5xx, ...) to count
              additionalProperties:
                type: integer
        counters:
          type: object
          description: memory counters since start (recall_hits, recall_misses, encounters, self_corrections, ...)
          additionalProperties:
            type: integer
    ProcedureOverride:
      type: object
      required: [procedure]
      additionalProperties: false
      properties:
        procedure:
          $ref: "#/components/schemas/Procedure"
        reason:
          type: string
          description: accepted; the history records "manual override"
    TaskSummary:
      type: object
      required: [name, instruction, origin, procedures, probes, hidden_states]
      properties:
        name:
          type: string
        instruction:
          type: string
        origin:
          type: string
          enum: [builtin, directory, registered]
        procedures:
          type: array
          items:
            $ref: "#/components/schemas/Procedure"
        probes:
          type: array
          items:
            $ref: "#/components/schemas/Procedure"
        hidden_states:
          type: integer
          description: number of hidden states
    TaskList:
      type: object
      required: [data]
      properties:
        data:
          type: array
          items:
            $ref: "#/components/schemas/TaskSummary"
    Task:
      type: object
      description: >-
        a task model (docs/design.md#the-task-model, docs/tasks.md);
        procedures and probes may be omitted (derived). In PUT
        /v1/tasks/{name} the name may be omitted (the path's is used).
        Any other field is a 400.
      required: [instruction, variables, operations, goal]
      properties:
        name:
          type: string
          pattern: "^[a-z0-9_-]{1,64}$"
        instruction:
          type: string
          minLength: 1
          maxLength: 4096
        description:
          type: string
          maxLength: 4096
        version:
          description: accepted and not used (a task file's own version, for its author)
        variables:
          type: object
        operations:
          type: object
        goal:
          type: object
        procedures:
          type: array
          items:
            $ref: "#/components/schemas/Procedure"
        probes:
          type: array
          items:
            $ref: "#/components/schemas/Procedure"
        between_encounters:
          type: string
          enum: [reset, persist]
        hints:
          type: string
          maxLength: 4096
    TaskView:
      description: the task model as held (procedures and probes filled in), plus hidden_states
      allOf:
        - $ref: "#/components/schemas/Task"
        - type: object
          properties:
            hidden_states:
              type: array
              items:
                type: object
                properties:
                  state:
                    type: object
                  optimal:
                    type: array
                    description: κ(s)
                    items:
                      $ref: "#/components/schemas/Procedure"
    Probe:
      type: object
      required: [status]
      properties:
        status:
          type: string
          enum: [ok, ready]
    Version:
      type: object
      required: [iomd, api, schema_version]
      properties:
        iomd:
          type: string
        api:
          type: string
        schema_version:
          type: integer
        tasks:
          type: integer
        vlm:
          type: string
          description: the VLM model, "" without one
    Backup:
      type: object
      required: [path, bytes]
      properties:
        path:
          type: string
        bytes:
          type: integer
    JsonRpcMessage:
      type: object
      description: >-
        one JSON-RPC 2.0 message: a request (with id), a notification
        (without), or a response to a server request
      required: [jsonrpc]
      properties:
        jsonrpc:
          type: string
          enum: ["2.0"]
        id:
          description: a string or an integer; absent in a notification
          oneOf:
            - type: string
            - type: integer
        method:
          type: string
          example: tools/call
        params:
          type: object
          example: {"name": "recall", "arguments": {"task": "microwave", "object_key": "asset-77"}}
    JsonRpcResponse:
      type: object
      required: [jsonrpc, id]
      properties:
        jsonrpc:
          type: string
          enum: ["2.0"]
        id:
          description: >-
            the request's id (a string or an integer); null when it could not
            be read (any JSON type here, as OpenAPI 3.0 cannot say "string,
            integer or null")
        result:
          type: object
          description: >-
            tools/call: {content: [{type: text, text}], structuredContent}
            or, when the tool failed, {content: [{type: text, text: <the
            REST error body>}], isError: true}
        error:
          type: object
          required: [code, message]
          properties:
            code:
              type: integer
              example: -32602
            message:
              type: string
