"""A small hand-written CommonRoad 2020a scenario for the loader tests, with known answers."""

from __future__ import annotations


def lanelet(lid, left, right, extra=""):
    def pts(ps):
        return "".join(f"<point><x>{x}</x><y>{y}</y></point>" for x, y in ps)

    bounds = f"<leftBound>{pts(left)}</leftBound><rightBound>{pts(right)}</rightBound>"
    return f'<lanelet id="{lid}">{bounds}{extra}</lanelet>'


def state(t, x, y, h, v, orient=None, accel=True):
    orient = orient or f"<exact>{h}</exact>"
    acc = "<acceleration><exact>0.5</exact></acceleration>" if accel else ""
    return (
        f"<position><point><x>{x}</x><y>{y}</y></point></position><orientation>{orient}</orientation>"
        f"<time><exact>{t}</exact></time><velocity><exact>{v}</exact></velocity>{acc}"
    )


def obstacle(oid, kind, states, length=4.0, width=2.0):
    init, *rest = states
    traj = "".join(f"<state>{s}</state>" for s in rest)
    return (
        f'<dynamicObstacle id="{oid}"><type>{kind}</type><shape><rectangle><length>{length}</length>'
        f"<width>{width}</width></rectangle></shape><initialState>{init}</initialState>"
        f"<trajectory>{traj}</trajectory></dynamicObstacle>"
    )


def scenario(lanelets=None, obstacles=None, extra="", dt="0.1"):
    """Lanelets 10 -> 11 along +x (y in [-2, 2]); 12 left of 10, same direction; 13 opposite, left of 12;
    11 is an incoming lanelet of an intersection whose left-turn successor is 14; traffic light 50 on 11."""
    if lanelets is None:
        lanelets = "".join(
            [
                lanelet(
                    10,
                    [(0, 2), (10, 2)],
                    [(0, -2), (10, -2)],
                    '<successor ref="11"/><adjacentLeft ref="12" drivingDir="same"/><trafficSignRef ref="40"/>',
                ),
                lanelet(
                    11,
                    [(10, 2), (20, 2), (30, 2)],
                    [(10, -2), (20, -2), (30, -2)],
                    '<predecessor ref="10"/><successor ref="14"/><stopLine><lineMarking>solid</lineMarking>'
                    '</stopLine><trafficSignRef ref="40"/><trafficSignRef ref="41"/><trafficLightRef ref="50"/>',
                ),
                lanelet(
                    12,
                    [(0, 6), (10, 6)],
                    [(0, 2), (10, 2)],
                    '<adjacentRight ref="10" drivingDir="same"/><adjacentLeft ref="13" drivingDir="opposite"/>',
                ),
                lanelet(13, [(10, 6), (0, 6)], [(10, 10), (0, 10)], '<adjacentLeft ref="12" drivingDir="opposite"/>'),
                lanelet(14, [(30, 2), (32, 10)], [(30, -2), (36, 10)], '<predecessor ref="11"/>'),
            ]
        )
    if obstacles is None:
        car = [state(t, 2.0 * t, 0.0, 0.0, 20.0) for t in range(8)]
        ped = [
            state(
                t,
                5.0,
                3.0 + 0.1 * t,
                1.5708,
                1.0,
                accel=False,
                orient="<intervalStart>1.5</intervalStart><intervalEnd>1.6</intervalEnd>",
            )
            for t in range(2, 5)
        ]
        bike = [state(t, 1.0 * t, 4.0, 0.0, 10.0, accel=False) for t in range(0, 3)]
        obstacles = (
            obstacle(100, "car", car)
            + obstacle(101, "pedestrian", ped, 0.6, 0.6)
            + obstacle(102, "bicycle", bike, 1.8, 0.7)
        )
    signs = (
        '<trafficSign id="40"><trafficSignElement><trafficSignID>R2-1</trafficSignID>'
        "<additionalValue>13.4112</additionalValue></trafficSignElement><virtual>true</virtual></trafficSign>"
        '<trafficSign id="41"><trafficSignElement><trafficSignID>274</trafficSignID>'
        "<additionalValue>11.176</additionalValue></trafficSignElement></trafficSign>"
    )
    light = (
        '<trafficLight id="50"><cycle><cycleElement><duration>3</duration><color>green</color></cycleElement>'
        "<cycleElement><duration>1</duration><color>yellow</color></cycleElement>"
        "<cycleElement><duration>2</duration><color>red</color></cycleElement><timeOffset>1</timeOffset>"
        "</cycle><direction>left</direction><active>true</active></trafficLight>"
    )
    inter = (
        '<intersection id="60"><incoming id="61"><incomingLanelet ref="11"/><successorsLeft ref="14"/>'
        "</incoming></intersection>"
    )
    return (
        f'<?xml version="1.0" ?><commonRoad benchmarkID="TEST_1_T-1" commonRoadVersion="2020a" '
        f'timeStepSize="{dt}"><scenarioTags><urban/><intersection/></scenarioTags>'
        f"{lanelets}{signs}{light}{inter}{obstacles}{extra}</commonRoad>"
    )
