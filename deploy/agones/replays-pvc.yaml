# The replay volume shared by every game server of the Fleet (fleet.yaml mounts it at
# /data/replays). Needs a storage class with ReadWriteMany (NFS, Filestore, EFS, Azure Files …):
# set storageClassName to yours.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: kappa-replays
  labels:
    app.kubernetes.io/name: kappa-arcade
spec:
  accessModes:
    - ReadWriteMany
  resources:
    requests:
      storage: 20Gi
