# The volume the tile pods write and the stitch pod reads: ReadWriteMany, since the tile pods
# run on several nodes at once (an NFS- or CephFS-backed storage class, for instance).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: tessera-tiles
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests: {storage: 1Gi}
