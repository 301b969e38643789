"""executive.v1.World: the simulated cell's state (objects, robot, gripper) and its scenes."""

from __future__ import annotations

import grpc
from executive_pb.executive.v1 import sim_pb2 as pb
from executive_pb.executive.v1 import sim_pb2_grpc as pb_grpc
from google.rpc import code_pb2

from executive.errors import InvalidRequestError, PreconditionError
from executive.resources import CELL_RESOURCES
from executive.service.errors import translate_errors
from executive.world import WorldHost
from sim.scene import SceneError, SceneExistsError


class SceneExists(PreconditionError):
    grpc_code = code_pb2.ALREADY_EXISTS


class WorldServicer(pb_grpc.WorldServicer):
    def __init__(self, host: WorldHost) -> None:
        self.host = host

    @translate_errors
    async def GetWorld(
        self, request: pb.GetWorldRequest, context: grpc.aio.ServicerContext
    ) -> pb.WorldState:
        return self.host.state()

    @translate_errors
    async def GetWorldSnapshot(
        self, request: pb.GetWorldSnapshotRequest, context: grpc.aio.ServicerContext
    ) -> pb.WorldSnapshot:
        return self.host.snapshot()

    @translate_errors
    async def ListScenes(
        self, request: pb.ListScenesRequest, context: grpc.aio.ServicerContext
    ) -> pb.ListScenesResponse:
        return pb.ListScenesResponse(scenes=self.host.scenes())

    @translate_errors
    async def ListResources(
        self, request: pb.ListResourcesRequest, context: grpc.aio.ServicerContext
    ) -> pb.ListResourcesResponse:
        return pb.ListResourcesResponse(
            resources=[
                pb.CellResource(name=r.name, description=r.description) for r in CELL_RESOURCES
            ]
        )

    @translate_errors
    async def SaveScene(
        self, request: pb.SaveSceneRequest, context: grpc.aio.ServicerContext
    ) -> pb.SaveSceneResponse:
        try:
            info, path = self.host.save_scene(request.name, overwrite=request.overwrite)
        except SceneExistsError as exc:
            raise SceneExists(str(exc)) from exc
        except SceneError as exc:
            raise InvalidRequestError(str(exc)) from exc
        return pb.SaveSceneResponse(scene=info, path=str(path))
