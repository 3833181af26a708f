import os

from rotation_service_client import Client
from rotation_service_client.api.quaternions import quaternions_multiply
from rotation_service_client.api.rotations import rotations_convert
from rotation_service_client.models import (
    AxisAngleRotation,
    ConvertRequest,
    MultiplyRequest,
    OutputKind,
    OutputSpec,
    Problem,
    QuaternionResponse,
    QuaternionValue,
    RotationResponse,
)

client = Client(base_url=os.environ.get("ROTATION_URL", "http://127.0.0.1:8000"))

# i j = k
product = quaternions_multiply.sync(
    client=client,
    body=MultiplyRequest(
        factors=[QuaternionValue(wxyz=[0, 1, 0, 0]), QuaternionValue(wxyz=[0, 0, 1, 0])]
    ),
)
assert isinstance(product, QuaternionResponse)
print(product.quaternion.wxyz)  # [0.0, 0.0, 0.0, 1.0]

# A quarter turn about z, as Euler angles (intrinsic zyx) in degrees
quarter_turn = AxisAngleRotation(type_="axis_angle", axis=[0, 0, 1], angle=90, degrees=True)
result = rotations_convert.sync(
    client=client,
    body=ConvertRequest(
        rotation=quarter_turn, output=OutputSpec(include=[OutputKind.EULER], degrees=True)
    ),
)
assert isinstance(result, RotationResponse)
print(result.rotation.euler.angles)  # [90.0, 0.0, 0.0]

# Errors are typed too: a 422 is a Problem (RFC 9457) pointing at the bad value
zero_axis = AxisAngleRotation(type_="axis_angle", axis=[0, 0, 0], angle=1)
problem = rotations_convert.sync(client=client, body=ConvertRequest(rotation=zero_axis))
assert isinstance(problem, Problem)
print(problem.status, problem.errors[0].pointer)  # 422 /rotation/axis
