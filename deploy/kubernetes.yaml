# The rotation service on Kubernetes: a Deployment, its Service, an autoscaler
# and a disruption budget. The service is stateless: any replica answers any
# request, so replicas sit behind the Service (or any load balancer) and the
# HorizontalPodAutoscaler adds or removes them by CPU. One uvicorn worker per
# pod; scale with replicas, not workers.
#
#   kubectl apply -f deploy/kubernetes.yaml
#
# Replace the image with the one you pushed. tests/test_deploy.py validates
# this file against the Kubernetes schemas (kubernetes-validate, strict) and
# checks that the probes, ports, user and variables match the app and the image.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: rotation-service
  labels:
    app.kubernetes.io/name: rotation-service
spec:
  replicas: 2
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: rotation-service
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: rotation-service
      # For a Prometheus whose pod discovery honours these (GET /metrics, on the
      # container's port; see docs/deployment.md#metrics).
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "8000"
        prometheus.io/path: /metrics
    spec:
      # preStop (5 s) + ROTATION_LAME_DUCK (0 s) + ROTATION_GRACEFUL_TIMEOUT (20 s)
      # fit inside this.
      terminationGracePeriodSeconds: 30
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: rotation-service
          image: rotation-service:1.0.0
          imagePullPolicy: IfNotPresent
          ports:
            - name: http
              containerPort: 8000
              protocol: TCP
          env:
            - name: ROTATION_WORKERS
              value: "1"
            - name: ROTATION_GRACEFUL_TIMEOUT
              value: "20"
            # No lame duck: the preStop pause has already taken the pod out of
            # the Service by the time SIGTERM comes (docs/deployment.md#stopping).
            - name: ROTATION_LAME_DUCK
              value: "0"
            # Longer than the idle timeout of most cloud load balancers (60 s),
            # so the balancer, not the server, closes idle connections.
            - name: ROTATION_KEEP_ALIVE_TIMEOUT
              value: "75"
            - name: ROTATION_LOG_LEVEL
              value: info
          # One worker is one core at most (the GIL). Its worst case for request
          # bodies is 4 x ROTATION_MAX_INFLIGHT_BYTES (4 x 256 MiB = 1 GiB) on top
          # of about 70 MB at rest (docs/deployment.md#memory-per-worker); the
          # 2 GiB limit holds that and a large list of unlike objects besides.
          resources:
            requests:
              cpu: 500m
              memory: 512Mi
            limits:
              cpu: "1"
              memory: 2Gi
          startupProbe:
            httpGet:
              path: /health
              port: http
            periodSeconds: 1
            failureThreshold: 30
          readinessProbe:
            httpGet:
              path: /ready
              port: http
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          livenessProbe:
            httpGet:
              path: /health
              port: http
            periodSeconds: 10
            # A large batch holds the GIL for a second or two: be patient.
            timeoutSeconds: 5
            failureThreshold: 3
          lifecycle:
            # Keep serving while the endpoint is taken out of the Service,
            # then SIGTERM: uvicorn drains the requests in flight.
            preStop:
              sleep:
                seconds: 5
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          # /tmp writable under the read-only root (with ROTATION_WORKERS above 1,
          # the workers' metrics folder is made there).
          volumeMounts:
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: tmp
          emptyDir:
            sizeLimit: 64Mi
---
apiVersion: v1
kind: Service
metadata:
  name: rotation-service
  labels:
    app.kubernetes.io/name: rotation-service
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: rotation-service
  ports:
    - name: http
      port: 80
      targetPort: http
      protocol: TCP
---
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: rotation-service
  labels:
    app.kubernetes.io/name: rotation-service
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: rotation-service
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
---
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: rotation-service
  labels:
    app.kubernetes.io/name: rotation-service
spec:
  minAvailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: rotation-service
